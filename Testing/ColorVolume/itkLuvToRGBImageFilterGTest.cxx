/*=========================================================================
 *
 *  Tests of LuvToRGBImageFilter: the inverse of RGBToLuvImageFilter.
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

TEST(LuvToRGBImageFilter, AllEightBitColorsRoundTrip)
{
  using InImage = itk::Image<RGB8, 2>;
  using LuvImage = itk::Image<LuvF, 2>;
  auto image = InImage::New();
  image->SetRegions(InImage::SizeType{ { 4096, 4096 } });
  image->Allocate();
  RGB8 * in = image->GetBufferPointer();
  for (unsigned int i = 0; i < (1u << 24); ++i)
  {
    in[i][0] = static_cast<unsigned char>(i & 255);
    in[i][1] = static_cast<unsigned char>((i >> 8) & 255);
    in[i][2] = static_cast<unsigned char>(i >> 16);
  }
  auto forward = itk::RGBToLuvImageFilter<InImage, LuvImage>::New();
  forward->SetInput(image);
  auto inverse = itk::LuvToRGBImageFilter<LuvImage, InImage>::New();
  inverse->SetInput(forward->GetOutput());
  inverse->Update();
  const RGB8 * out = inverse->GetOutput()->GetBufferPointer();
  unsigned int mismatches = 0;
  for (unsigned int i = 0; i < (1u << 24); ++i)
  {
    if (out[i] != in[i])
    {
      if (++mismatches < 5)
      {
        ADD_FAILURE() << in[i] << " came back as " << out[i];
      }
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(LuvToRGBImageFilter, InverseOfNamedColorsAndProfiles)
{
  for (const itk::ColorProfile & p :
       { itk::ColorProfile::SRGB(), itk::ColorProfile::NTSC1953(), itk::ColorProfile::NTSC1953Linear() })
  {
    const double rgb[3] = { 0.8, 0.25, 0.6 };
    const LuvD luv = Convert<RGBD, LuvD>(RGBD(rgb), p);
    using LI = itk::Image<LuvD, 2>;
    auto image = LI::New();
    image->SetRegions(LI::SizeType{ { 1, 1 } });
    image->Allocate();
    image->FillBuffer(luv);
    auto inv = itk::LuvToRGBImageFilter<LI, itk::Image<RGBD, 2>>::New();
    inv->SetInput(image);
    inv->SetProfile(p);
    inv->Update();
    const RGBD back = inv->GetOutput()->GetPixel({ { 0, 0 } });
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(back[k], rgb[k], 1e-12) << p.GetName();
    }
  }
}

TEST(LuvToRGBImageFilter, ThreadAndStreamInvariance2DAnd3D)
{
  COLORVOL_REQUIRE_DATA(slicePath, "visible-woman/VisibleWomanHeadSlice.png");
  COLORVOL_REQUIRE_DATA(volumePath, "vhf-orbit/VHFColor.mhd");
  {
    using InImage = itk::Image<RGB8, 2>;
    auto luv = itk::RGBToLuvImageFilter<InImage, itk::Image<LuvF, 2>>::New();
    luv->SetInput(ColorVolumeTest::ReadImage<InImage>(slicePath));
    auto inverse = itk::LuvToRGBImageFilter<itk::Image<LuvF, 2>, InImage>::New();
    inverse->SetInput(luv->GetOutput());
    auto back = ColorVolumeTest::ExpectThreadAndStreamInvariance(inverse.GetPointer());
    // The round trip returns the photograph.
    EXPECT_TRUE(
      ColorVolumeTest::BitIdentical(ColorVolumeTest::ReadImage<InImage>(slicePath).GetPointer(), back.GetPointer()));
  }
  {
    using InImage = itk::Image<RGB8, 3>;
    auto luv = itk::RGBToLuvImageFilter<InImage, itk::Image<LuvD, 3>>::New();
    luv->SetInput(ColorVolumeTest::ReadImage<InImage>(volumePath));
    auto inverse = itk::LuvToRGBImageFilter<itk::Image<LuvD, 3>, itk::Image<RGBF, 3>>::New();
    inverse->SetInput(luv->GetOutput());
    ColorVolumeTest::ExpectThreadAndStreamInvariance(inverse.GetPointer(), 4);
    ColorVolumeTest::ExpectProgressReported(inverse.GetPointer());
  }
}
