/*=========================================================================
 *
 *  Tests of SliceStackImageReader: a stack of slices becomes one volume in numeric order, and a
 *  stack that is not one grid is refused, naming the slice.
 *
 *=========================================================================*/
#include "itkImageFileChecks.h"
#include "itkRGBPixel.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageSeriesReader.h"
#include "itkSliceStackImageReader.h"

#include "ColorVolumeTestHelpers.h"

#include <cstdio>

namespace
{
using RGBImage3 = itk::Image<itk::RGBPixel<unsigned char>, 3>;
using Slice = itk::Image<itk::RGBPixel<unsigned char>, 2>;

/** A fresh folder of PNG slices; slice n of width \a widths[i] has every pixel (n, 2 n, 3 n). */
std::string
SliceFolder(const std::string & name, const std::vector<std::pair<int, unsigned int>> & slices)
{
  const std::string dir = ColorVolumeTest::OutputDir() + "/" + name;
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  for (const auto & s : slices)
  {
    const unsigned char c[3] = { static_cast<unsigned char>(s.first),
                                 static_cast<unsigned char>(2 * s.first),
                                 static_cast<unsigned char>(3 * s.first) };
    const auto image = ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 2>(
      { { s.second, 6 } }, [&](const itk::Index<2> &) { return itk::RGBPixel<unsigned char>(c); });
    ColorVolumeTest::WriteImage(image.GetPointer(), dir + "/s" + std::to_string(s.first) + ".png");
  }
  return dir;
}

RGBImage3::Pointer
Read(const std::string & pattern)
{
  itk::ImageFileChecks::PreferOpenImageIOForPNGAndJPEG();
  auto reader = itk::SliceStackImageReader<RGBImage3>::New();
  reader->SetPattern(pattern);
  reader->Update();
  return reader->GetOutput();
}
} // namespace

TEST(SliceStackImageReader, SlicesInNumericOrder)
{
  const std::string dir = SliceFolder("stack_order", { { 10, 8 }, { 8, 8 }, { 9, 8 } });
  const auto volume = Read(dir);
  EXPECT_EQ(volume->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 8, 6, 3 } }));
  for (int z = 0; z < 3; ++z)
  {
    EXPECT_EQ(int(volume->GetPixel({ { 3, 2, z } })[1]), 2 * (8 + z)) << z;
  }
  auto reader = itk::SliceStackImageReader<RGBImage3>::New();
  EXPECT_STREQ(reader->GetNameOfClass(), "SliceStackImageReader");
  reader->SetPattern(dir + "/s%d.png");
  reader->SetSliceRange(9, 10);
  reader->Update();
  EXPECT_EQ(reader->GetOutput()->GetLargestPossibleRegion().GetSize(2), 2u);
  EXPECT_EQ(int(reader->GetOutput()->GetPixel({ { 0, 0, 0 } })[0]), 9);
}

TEST(SliceStackImageReader, AStackThatIsNotOneGridIsRefused)
{
  COLORVOL_EXPECT_ITK_EXCEPTION(Read(SliceFolder("stack_sizes", { { 1, 8 }, { 2, 8 }, { 3, 7 } })),
                                "s3.png' is 7x6, the first slice");
  COLORVOL_EXPECT_ITK_EXCEPTION(Read(SliceFolder("stack_gap", { { 1, 8 }, { 2, 8 }, { 4, 8 } })),
                                "slice numbering has a gap",
                                "s2.png' is followed by");
  COLORVOL_EXPECT_ITK_EXCEPTION(Read(ColorVolumeTest::OutputDir() + "/stack_none_*.png"), "no slice files match");
}

TEST(SliceStackImageReader, TheVisibleHumanHeadStack)
{
  COLORVOL_REQUIRE_DATA(folder, "vhp-head/1020.jpg");
  const auto volume = Read(folder.substr(0, folder.size() - 9));
  EXPECT_EQ(volume->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 512, 304, 29 } }));
  // The published background is white; the middle of the middle slice is brain, not white.
  const auto corner = volume->GetPixel({ { 2, 2, 14 } });
  const auto middle = volume->GetPixel({ { 256, 152, 14 } });
  EXPECT_GT(int(corner[0]) + corner[1] + corner[2], 3 * 240);
  EXPECT_LT(int(middle[0]) + middle[1] + middle[2], 3 * 220);
}

TEST(SliceStackImageReader, OnlyTheRequestedSlicesAreDecodedInParallelAsITKsSeriesReaderReadsThem)
{
  // Nine 37 x 23 PNG slices of varied colors. After the stack's headers are checked
  // (UpdateOutputInformation), slices 0-1 and 7-8 are moved away: the middle slab (slices 3-5, a
  // box within them) still reads, on 1 and 2 threads, the same voxels as ITK's ImageSeriesReader
  // gives from the whole files; the whole stack, asked for the same way, fails naming a moved
  // slice (the negative control: a slab read did not open them).
  itk::ImageFileChecks::PreferOpenImageIOForPNGAndJPEG();
  const std::string dir = ColorVolumeTest::OutputDir() + "/stack_slab";
  std::system(("rm -rf '" + dir + "' '" + dir + "_away' && mkdir -p '" + dir + "' '" + dir + "_away'").c_str());
  std::vector<std::string> files;
  for (int n = 0; n < 9; ++n)
  {
    const auto image =
      ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 2>({ { 37, 23 } }, [&](const itk::Index<2> & i) {
        itk::RGBPixel<unsigned char> c;
        c[0] = static_cast<unsigned char>(7 * i[0] + 3 * n);
        c[1] = static_cast<unsigned char>(11 * i[1] + 29 * n);
        c[2] = static_cast<unsigned char>((i[0] * i[1] + 5 * n) % 256);
        return c;
      });
    files.push_back(dir + "/s" + std::to_string(10 + n) + ".png");
    ColorVolumeTest::WriteImage(image.GetPointer(), files.back());
  }
  auto series = itk::ImageSeriesReader<RGBImage3>::New();
  series->SetFileNames(files);
  series->Update();
  const RGBImage3 * whole = series->GetOutput();
  const auto moveAway = [&](bool away) {
    for (int n : { 0, 1, 7, 8 })
    {
      const std::string name = "/s" + std::to_string(10 + n) + ".png";
      const std::string from = away ? dir + name : dir + "_away" + name, to = away ? dir + "_away" + name : dir + name;
      ASSERT_EQ(std::rename(from.c_str(), to.c_str()), 0) << from;
    }
  };
  itk::ImageRegion<3> slab;
  slab.SetIndex({ { 5, 2, 3 } });
  slab.SetSize({ { 30, 19, 3 } });
  for (int threads : { 1, 2 })
  {
    auto reader = itk::SliceStackImageReader<RGBImage3>::New();
    reader->SetPattern(dir);
    reader->SetNumberOfWorkUnits(threads);
    reader->UpdateOutputInformation();
    moveAway(true);
    reader->GetOutput()->SetRequestedRegion(slab);
    EXPECT_NO_THROW(reader->Update());
    moveAway(false);
    const RGBImage3 * out = reader->GetOutput();
    EXPECT_EQ(out->GetBufferedRegion(), slab);
    size_t differ = 0;
    itk::ImageRegionConstIteratorWithIndex<RGBImage3> it(out, slab);
    for (; !it.IsAtEnd(); ++it)
    {
      differ += it.Get() != whole->GetPixel(it.GetIndex());
    }
    EXPECT_EQ(differ, 0u) << threads << " threads";
  }
  auto reader = itk::SliceStackImageReader<RGBImage3>::New();
  reader->SetPattern(dir);
  reader->UpdateOutputInformation();
  moveAway(true);
  std::string message;
  try
  {
    reader->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    message = e.GetDescription();
  }
  moveAway(false);
  const bool namesAMovedSlice =
    message.find("s10.png") != std::string::npos || message.find("s11.png") != std::string::npos ||
    message.find("s17.png") != std::string::npos || message.find("s18.png") != std::string::npos;
  EXPECT_TRUE(namesAMovedSlice) << "the whole stack's error: '" << message << "'";
}

TEST(SliceStackImageReader, BricksOfAStackDecodeEachSliceOnceWhileTheSlicesFitTheCache)
{
  // Nine 37 x 23 PNG slices, pulled as 3 x 3 x 3 = 27 bricks of at most 13 x 8 x 3 voxels (a
  // bricked caster's requests), on 1 and 2 threads. With a cache that holds the stack, every slice
  // is decoded once and the voxels equal ITK's ImageSeriesReader's; with a cache of two slices and
  // without a cache the voxels are the same, and the slices are decoded again for later bricks
  // (the negative control: the count does see repeated decodes).
  itk::ImageFileChecks::PreferOpenImageIOForPNGAndJPEG();
  const std::string dir = ColorVolumeTest::OutputDir() + "/stack_cache";
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  std::vector<std::string> files;
  for (int n = 0; n < 9; ++n)
  {
    const auto image =
      ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 2>({ { 37, 23 } }, [&](const itk::Index<2> & i) {
        itk::RGBPixel<unsigned char> c;
        c[0] = static_cast<unsigned char>(5 * i[0] + 13 * n);
        c[1] = static_cast<unsigned char>(9 * i[1] + 31 * n);
        c[2] = static_cast<unsigned char>((i[0] * i[1] + 7 * n) % 256);
        return c;
      });
    files.push_back(dir + "/s" + std::to_string(n) + ".png");
    ColorVolumeTest::WriteImage(image.GetPointer(), files.back());
  }
  auto series = itk::ImageSeriesReader<RGBImage3>::New();
  series->SetFileNames(files);
  series->Update();
  const RGBImage3 * whole = series->GetOutput();
  // A slice as the cache counts it: the 64-byte lines its aligned buffer occupies.
  const itk::SizeValueType sliceBytes = itk::ColorVolumeDetail::AllocatedBytes(37 * 23 * 3);
  EXPECT_EQ(itk::SliceStackImageReader<RGBImage3>::CacheBytesOf(itk::ImageRegion<3>(itk::Size<3>{ { 37, 23, 9 } })),
            9 * sliceBytes);
  struct Case
  {
    itk::SizeValueType cacheBytes;
    itk::SizeValueType minDecodes, maxDecodes;
  };
  // 27 bricks of 3 slices: 81 slice requests, 9 slices.
  for (const Case c : { Case{ 9 * sliceBytes, 9, 9 }, Case{ 2 * sliceBytes, 10, 81 }, Case{ 0, 81, 81 } })
  {
    for (int threads : { 1, 2 })
    {
      auto reader = itk::SliceStackImageReader<RGBImage3>::New();
      reader->SetPattern(dir);
      reader->SetNumberOfWorkUnits(threads);
      reader->SetSliceCacheBytes(c.cacheBytes);
      reader->UpdateOutputInformation();
      size_t differ = 0;
      for (long bz = 0; bz < 3; ++bz)
      {
        for (long by = 0; by < 3; ++by)
        {
          for (long bx = 0; bx < 3; ++bx)
          {
            itk::ImageRegion<3> brick;
            brick.SetIndex({ { 13 * bx, 8 * by, 3 * bz } });
            brick.SetSize({ { bx < 2 ? 13u : 11u, by < 2 ? 8u : 7u, 3u } });
            reader->GetOutput()->SetRequestedRegion(brick);
            reader->GetOutput()->PropagateRequestedRegion();
            reader->GetOutput()->UpdateOutputData();
            const RGBImage3 * out = reader->GetOutput();
            EXPECT_TRUE(out->GetBufferedRegion().IsInside(brick));
            itk::ImageRegionConstIteratorWithIndex<RGBImage3> it(out, brick);
            for (; !it.IsAtEnd(); ++it)
            {
              differ += it.Get() != whole->GetPixel(it.GetIndex());
            }
          }
        }
      }
      EXPECT_EQ(differ, 0u) << c.cacheBytes << " bytes of cache, " << threads << " threads";
      EXPECT_GE(reader->GetNumberOfSliceDecodes(), c.minDecodes) << c.cacheBytes << " bytes of cache";
      EXPECT_LE(reader->GetNumberOfSliceDecodes(), c.maxDecodes) << c.cacheBytes << " bytes of cache";
      EXPECT_LE(reader->GetSliceCacheBytesUsed(), c.cacheBytes);
    }
  }
}
