/*=========================================================================
 *
 *  Tests of ColorVolumeDetail::OutputBufferRecycler: reuse only where nobody else holds the buffer.
 *
 *=========================================================================*/
#include "itkColorVolumeMath.h"
#include "itkLuvToRGBImageFilter.h"
#include "itkRGBToLuvImageFilter.h"

#include "ColorVolumeTestHelpers.h"
#include "LuvTestHelpers.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <utility>

using namespace LuvTest;

TEST(OutputBufferRecycler, ReusesTheBufferOnlyWhenNobodyElseHoldsIt)
{
  using Image = itk::Image<LuvF, 3>;
  using Recycler = itk::ColorVolumeDetail::OutputBufferRecycler<Image>;
  const Image::RegionType whole(Image::SizeType{ { 32, 16, 8 } });
  auto image = Image::New();
  Recycler recycler;
  image->SetRegions(whole);
  recycler.Allocate(image);
  const Image::PixelContainer * first = image->GetPixelContainer();
  ASSERT_EQ(first, recycler.GetKeptContainer());
  ASSERT_EQ(whole.GetNumberOfPixels(), first->Size());

  // What the pipeline does before each update: the image drops its container; the recycler's
  // reference keeps it alive, so the identity below is not a coincidence of the allocator.
  image->Initialize();
  image->SetRegions(whole);
  recycler.Allocate(image);
  EXPECT_EQ(first, image->GetPixelContainer());

  // A user holding the container (as through DisconnectPipeline) keeps it to themselves.
  Image::PixelContainerPointer held = image->GetPixelContainer();
  image->Initialize();
  image->SetRegions(whole);
  recycler.Allocate(image);
  EXPECT_NE(held.GetPointer(), image->GetPixelContainer());
  EXPECT_EQ(image->GetPixelContainer(), recycler.GetKeptContainer());
  EXPECT_EQ(whole.GetNumberOfPixels(), held->Size());

  // A smaller piece reuses the buffer down to half its capacity, not below.
  const Image::PixelContainer * second = image->GetPixelContainer();
  image->Initialize();
  image->SetRegions(Image::RegionType(Image::SizeType{ { 32, 16, 4 } }));
  recycler.Allocate(image);
  EXPECT_EQ(second, image->GetPixelContainer());
  EXPECT_EQ(whole.GetNumberOfPixels() / 2, image->GetPixelContainer()->Size());
  image->Initialize();
  image->SetRegions(Image::RegionType(Image::SizeType{ { 32, 16, 3 } }));
  recycler.Allocate(image);
  // A new buffer (the old one is freed first, so its container's address may come back).
  EXPECT_EQ(32u * 16u * 3u, image->GetPixelContainer()->Capacity());
  EXPECT_EQ(image->GetPixelContainer(), recycler.GetKeptContainer());
  (void)second;

  // Its buffers start at a 64-byte line, from 2 MiB on at a 2 MiB page (operator new[] gives 16
  // bytes past a line); an import pointer given by the user is left to ImportImageContainer.
  EXPECT_EQ(0u, reinterpret_cast<uintptr_t>(image->GetBufferPointer()) % 64);
  image->Initialize();
  image->SetRegions(Image::RegionType(Image::SizeType{ { 256, 256, 4 } })); // 3 MB
  recycler.Allocate(image);
  EXPECT_EQ(0u, reinterpret_cast<uintptr_t>(image->GetBufferPointer()) % (size_t(1) << 21));
  image->GetPixelContainer()->SetImportPointer(new LuvF[10], 10, true); // freed by delete[]
  EXPECT_EQ(10u, image->GetPixelContainer()->Size());

  // ReleaseDataFlag: the memory must go, so nothing is kept.
  image->ReleaseDataFlagOn();
  image->Initialize();
  image->SetRegions(whole);
  recycler.Allocate(image);
  EXPECT_EQ(nullptr, recycler.GetKeptContainer());
  EXPECT_EQ(whole.GetNumberOfPixels(), image->GetPixelContainer()->Size());
}
