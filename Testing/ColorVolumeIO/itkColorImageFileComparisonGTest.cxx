/*=========================================================================
 *
 *  Tests of ColorImageFileComparison: per channel, what a luminance comparison misses; the
 *  tolerance in codes; the figures of its one line; the difference image; files it cannot read.
 *
 *=========================================================================*/
#include "itkColorImageFileComparison.h"
#include "itkRGBAPixel.h"
#include "itkRGBPixel.h"

#include "ColorVolumeTestHelpers.h"

namespace
{
using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;

std::string
Uniform(const std::string & name, unsigned char r, unsigned char g, unsigned char b, unsigned int width = 8)
{
  const unsigned char c[3] = { r, g, b };
  auto image = RGBImage::New();
  image->SetRegions(RGBImage::SizeType{ { width, 8 } });
  image->Allocate();
  image->FillBuffer(itk::RGBPixel<unsigned char>(c));
  const std::string path = ColorVolumeTest::OutputDir() + "/" + name;
  ColorVolumeTest::WriteImage(image.GetPointer(), path);
  return path;
}

itk::ColorImageFileComparison::Pointer
Compare(const std::string & a, const std::string & b, double tolerance)
{
  auto comparison = itk::ColorImageFileComparison::New();
  comparison->SetBaselineFileName(a);
  comparison->SetTestFileName(b);
  comparison->SetTolerance(tolerance);
  comparison->Compare();
  return comparison;
}
} // namespace

TEST(ColorImageFileComparison, PerChannelSeesWhatLuminanceMisses)
{
  // Pure blue and a dark red of the same luminance: ITK's luminance reading cannot tell them
  // apart, the per-channel comparison must.
  const std::string a = Uniform("compare_blue.png", 0, 0, 255);
  const std::string b = Uniform("compare_darkred.png", 87, 0, 0);
  auto la = ColorVolumeTest::ReadImage<itk::Image<unsigned char, 2>>(a);
  auto lb = ColorVolumeTest::ReadImage<itk::Image<unsigned char, 2>>(b);
  EXPECT_LE(std::abs(int(la->GetPixel({ { 3, 3 } })) - int(lb->GetPixel({ { 3, 3 } }))), 1); // the trap
  const auto same = Compare(a, a, 0.0);
  EXPECT_TRUE(same->IsEqual()) << same->GetSummary();
  const auto different = Compare(a, b, 1.0 / 255);
  EXPECT_FALSE(different->IsEqual());
  EXPECT_TRUE(different->GetError().empty()) << different->GetError();
  EXPECT_EQ(different->GetNumberOfFailingPixels(), 64u);
  EXPECT_EQ(different->GetNumberOfPixels(), 64u);
  ASSERT_EQ(different->GetMaximumDifferences().size(), 3u);
  EXPECT_NEAR(different->GetMaximumDifferences()[0], 87.0 / 255.0, 1e-6);
  EXPECT_EQ(different->GetMaximumDifferences()[1], 0.0);
  EXPECT_NEAR(different->GetMaximumDifferences()[2], 1.0, 1e-6);
  EXPECT_NE(different->GetSummary().find("differ within"), std::string::npos) << different->GetSummary();
  EXPECT_NE(different->GetSummary().find("64 of 64 pixels beyond"), std::string::npos) << different->GetSummary();
}

TEST(ColorImageFileComparison, TheToleranceCountsCodes)
{
  // Two codes apart in green: equal within 2/255, not within 1/255 (negative control).
  const std::string a = Uniform("compare_code10.png", 10, 10, 10);
  const std::string b = Uniform("compare_code12.png", 10, 12, 10);
  EXPECT_TRUE(Compare(a, b, 2.0 / 255)->IsEqual());
  const auto strict = Compare(a, b, 1.0 / 255);
  EXPECT_FALSE(strict->IsEqual());
  EXPECT_NEAR(strict->GetMaximumDifferences()[1] * 255.0, 2.0, 1e-4);
  EXPECT_NEAR(strict->GetRMSDifferences()[1] * 255.0, 2.0, 1e-4);
  // The difference image: |A - B| times 8 in green, 0 elsewhere.
  auto diff = itk::ColorImageFileComparison::New();
  diff->SetBaselineFileName(a);
  diff->SetTestFileName(b);
  diff->SetDiffFileName(ColorVolumeTest::OutputDir() + "/compare_diff.png");
  diff->Compare();
  const auto d = ColorVolumeTest::ReadImage<RGBImage>(ColorVolumeTest::OutputDir() + "/compare_diff.png");
  EXPECT_EQ(int(d->GetPixel({ { 4, 4 } })[0]), 0);
  EXPECT_EQ(int(d->GetPixel({ { 4, 4 } })[1]), 16);
  EXPECT_EQ(int(d->GetPixel({ { 4, 4 } })[2]), 0);
}

TEST(ColorImageFileComparison, FilesThatCannotBeCompared)
{
  const std::string a = Uniform("compare_small.png", 1, 2, 3);
  auto rgba = itk::Image<itk::RGBAPixel<unsigned char>, 2>::New();
  rgba->SetRegions(itk::Size<2>{ { 8, 8 } });
  rgba->Allocate();
  rgba->FillBuffer(itk::RGBAPixel<unsigned char>(static_cast<unsigned char>(1)));
  const std::string b = ColorVolumeTest::OutputDir() + "/compare_rgba.png";
  ColorVolumeTest::WriteImage(rgba.GetPointer(), b);
  const auto channels = Compare(a, b, 1.0);
  EXPECT_FALSE(channels->IsEqual());
  EXPECT_TRUE(channels->GetError().empty()) << channels->GetError(); // they differ, as files
  EXPECT_EQ(channels->GetSummary(), "differ: 8x8 pixels of 3 channels against 8x8 pixels of 4 channels");
  const std::string c = Uniform("compare_wide.png", 1, 2, 3, 9);
  EXPECT_EQ(Compare(a, c, 1.0)->GetSummary(), "differ: 8x8 pixels of 3 channels against 9x8 pixels of 3 channels");
  const auto missing = Compare(a, ColorVolumeTest::OutputDir() + "/compare_none.png", 1.0);
  EXPECT_FALSE(missing->IsEqual());
  EXPECT_NE(missing->GetError().find("cannot read"), std::string::npos) << missing->GetError();
  EXPECT_NE(missing->GetSummary().find("not compared"), std::string::npos);
  auto bad = itk::ColorImageFileComparison::New();
  bad->SetTolerance(-1.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(
    bad->Compare(), "ColorImageFileComparison", "Tolerance must be finite and >= 0, got -1");
}
