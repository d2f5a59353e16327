/*=========================================================================
 *
 *  Regression on real Visible Human data: the paper's Fig. 2 (L*, u*, v* components), Fig. 6
 *  (RGB and L*u*v* gradient magnitudes) and Fig. 8 (L*u*v* eq. 18 dot product opacity) on a 2-D
 *  slice and a 3-D volume, against baselines in Testing/Data/Baseline.
 *
 *  2-D baselines are 16-bit PNGs through each feature's fixed window (viewable as they are); 3-D
 *  baselines are float MetaImages. Every comparison has negative controls that must fail: a
 *  one-pixel perturbation, and a neighbouring variant of the same feature.
 *
 *  COLORVOL_REGENERATE_BASELINES=1 writes new baselines into the source tree instead of comparing
 *  (look at them before committing). The outputs of every run are written under the build folder.
 *
 *=========================================================================*/
#include "ColorVolumeFeatures.h"
#include "itkTestingComparisonImageFilter.h"
#include "itkExtractImageFilter.h"

#include "ColorVolumeTestHelpers.h"
#include "ColorVolumeImageCompare.h"

#include <cstdlib>
#include <map>

namespace
{
bool
Regenerating()
{
  const char * env = std::getenv("COLORVOL_REGENERATE_BASELINES");
  return env != nullptr && std::string(env) == "1";
}

/** Pixels of \a test that differ from \a valid by more than \a threshold (the images must share
 * their geometry). */
template <typename TImage>
itk::SizeValueType
CountDifferences(const TImage * valid, const TImage * test, double threshold)
{
  if (valid->GetLargestPossibleRegion() != test->GetLargestPossibleRegion())
  {
    ADD_FAILURE() << "baseline region " << valid->GetLargestPossibleRegion() << " differs from "
                  << test->GetLargestPossibleRegion();
    return valid->GetLargestPossibleRegion().GetNumberOfPixels();
  }
  using DiffImage = itk::Image<double, TImage::ImageDimension>;
  auto compare = itk::Testing::ComparisonImageFilter<TImage, DiffImage>::New();
  compare->SetValidInput(valid);
  compare->SetTestInput(test);
  compare->SetDifferenceThreshold(threshold);
  compare->SetToleranceRadius(0);
  compare->Update();
  return compare->GetNumberOfPixelsWithDifferences();
}

/** A copy of \a image with one pixel near its centre moved by \a delta. */
template <typename TImage>
typename TImage::Pointer
PerturbOnePixel(const TImage * image, double delta)
{
  auto copy = ColorVolumeTest::DeepCopy(image);
  auto index = copy->GetLargestPossibleRegion().GetIndex();
  for (unsigned int k = 0; k < TImage::ImageDimension; ++k)
  {
    index[k] += copy->GetLargestPossibleRegion().GetSize(k) / 2;
  }
  using PixelType = typename TImage::PixelType;
  const double value = static_cast<double>(copy->GetPixel(index));
  const double max = static_cast<double>(std::numeric_limits<PixelType>::max());
  copy->SetPixel(index, static_cast<PixelType>(value + delta <= max ? value + delta : value - delta));
  return copy;
}

using Features2 = std::vector<ColorVolumeFeatures::Feature<2>>;
using Features3 = std::vector<ColorVolumeFeatures::Feature<3>>;

/** The neighbouring variant of each feature, for the negative controls: same feature computed with
 * the paper's NTSC profile instead of sRGB (components, L*u*v* gradient), eq. 17 instead of 18,
 * or RGB with its blue channel weighted 0.9. */
template <unsigned int D>
std::map<std::string, typename itk::Image<float, D>::Pointer>
Variants(const itk::Image<itk::RGBPixel<unsigned char>, D> * rgb)
{
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, D>;
  using GradientImage = itk::Image<itk::Vector<float, D>, D>;
  using FloatImage = itk::Image<float, D>;
  std::map<std::string, typename FloatImage::Pointer> variants;
  for (auto & f : ColorVolumeFeatures::Compute<D>(rgb, itk::ColorProfile::NTSC1953()))
  {
    variants[f.name] = f.image;
  }
  auto rgbGradient = itk::ColorDistanceGradientFilter<RGBImage, GradientImage>::New();
  rgbGradient->SetInput(rgb);
  const double w[3] = { 1.0, 1.0, 0.9 };
  rgbGradient->SetChannelWeights(itk::FixedArray<double, 3>(w));
  auto magnitude = itk::VectorMagnitudeImageFilter<GradientImage, FloatImage>::New();
  magnitude->SetInput(rgbGradient->GetOutput());
  magnitude->Update();
  variants["rgb_gradient_magnitude"] = magnitude->GetOutput();

  using LuvImage = itk::Image<itk::Vector<float, 3>, D>;
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(rgb);
  auto luvGradient = itk::ColorDistanceGradientFilter<LuvImage, GradientImage>::New();
  luvGradient->SetInput(luv->GetOutput());
  auto dot = itk::GradientDotOpacityFilter<GradientImage, FloatImage>::New();
  dot->SetInput(luvGradient->GetOutput());
  dot->SetMode(itk::GradientDotOpacityFilterEnums::Mode::WeightedAngularDifference);
  dot->Update();
  variants["luv_dot_eq18"] = dot->GetOutput();
  return variants;
}
} // namespace

TEST(ColorVolumeRegression, VisibleWomanHeadSlice2D)
{
  COLORVOL_REQUIRE_DATA(path, "visible-woman/VisibleWomanHeadSlice.png");
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;
  using Image16 = itk::Image<unsigned short, 2>;
  auto rgb = ColorVolumeTest::ReadImage<RGBImage>(path);
  const Features2 features = ColorVolumeFeatures::Compute<2>(rgb);
  auto variants = Variants<2>(rgb);
  constexpr double tolerance = 2.0; // 16-bit codes: 3e-5 of each window
  ASSERT_EQ(features.size(), 6u);
  for (const auto & f : features)
  {
    const std::string name = "VisibleWomanHeadSlice_" + f.name + ".png";
    auto actual = ColorVolumeFeatures::Quantize<unsigned short, 2>(f);
    ColorVolumeTest::WriteImage(actual.GetPointer(), ColorVolumeTest::OutputDir() + "/" + name);
    const std::string baselinePath = ColorVolumeTest::BaselineDir() + "/" + name;
    if (Regenerating())
    {
      ColorVolumeTest::WriteImage(actual.GetPointer(), baselinePath);
      continue;
    }
    ASSERT_TRUE(ColorVolumeTest::FileExists(baselinePath)) << baselinePath;
    auto baseline = ColorVolumeTest::ReadImage<Image16>(baselinePath);
    EXPECT_EQ(CountDifferences(baseline.GetPointer(), actual.GetPointer(), tolerance), 0u) << name;

    // Negative controls: one pixel off by 3x the tolerance, and the neighbouring variant.
    auto perturbed = PerturbOnePixel(actual.GetPointer(), 3 * tolerance);
    EXPECT_EQ(CountDifferences(baseline.GetPointer(), perturbed.GetPointer(), tolerance), 1u) << name;
    ColorVolumeFeatures::Feature<2> variant{ f.name, "", f.windowMaximum, variants.at(f.name) };
    auto other = ColorVolumeFeatures::Quantize<unsigned short, 2>(variant);
    EXPECT_GT(CountDifferences(baseline.GetPointer(), other.GetPointer(), tolerance), 100u)
      << name << ": the variant passed the comparison";
  }
}

TEST(ColorVolumeRegression, VHFColorVolume3D)
{
  COLORVOL_REQUIRE_DATA(path, "vhf-orbit/VHFColor.mhd");
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  using FloatImage = itk::Image<float, 3>;
  auto rgb = ColorVolumeTest::ReadImage<RGBImage>(path);
  const Features3 features = ColorVolumeFeatures::Compute<3>(rgb);
  auto variants = Variants<3>(rgb);
  ASSERT_EQ(features.size(), 6u);
  for (const auto & f : features)
  {
    const std::string name = "VHFColor_" + f.name + ".mha";
    const double tolerance = 1e-4 * f.windowMaximum;
    ColorVolumeTest::WriteImage(f.image.GetPointer(), ColorVolumeTest::OutputDir() + "/" + name);
    // A preview of the middle slice, for looking at.
    {
      auto extract = itk::ExtractImageFilter<FloatImage, itk::Image<float, 2>>::New();
      auto region = f.image->GetLargestPossibleRegion();
      region.SetIndex(2, region.GetSize(2) / 2);
      region.SetSize(2, 0);
      extract->SetInput(f.image);
      extract->SetExtractionRegion(region);
      extract->SetDirectionCollapseToIdentity();
      extract->Update();
      ColorVolumeFeatures::Feature<2> slice{ f.name, "", f.windowMaximum, extract->GetOutput() };
      ColorVolumeTest::WriteImage(ColorVolumeFeatures::Quantize<unsigned char, 2>(slice).GetPointer(),
                                  ColorVolumeTest::OutputDir() + "/VHFColor_" + f.name + "_slice5.png");
    }
    const std::string baselinePath = ColorVolumeTest::BaselineDir() + "/" + name;
    if (Regenerating())
    {
      ColorVolumeTest::WriteImage(f.image.GetPointer(), baselinePath);
      continue;
    }
    ASSERT_TRUE(ColorVolumeTest::FileExists(baselinePath)) << baselinePath;
    auto baseline = ColorVolumeTest::ReadImage<FloatImage>(baselinePath);
    EXPECT_EQ(CountDifferences(baseline.GetPointer(), f.image.GetPointer(), tolerance), 0u) << name;

    auto perturbed = PerturbOnePixel(f.image.GetPointer(), 3 * tolerance);
    EXPECT_EQ(CountDifferences(baseline.GetPointer(), perturbed.GetPointer(), tolerance), 1u) << name;
    EXPECT_GT(CountDifferences(baseline.GetPointer(), variants.at(f.name).GetPointer(), tolerance), 100u)
      << name << ": the variant passed the comparison";
  }
}

TEST(ColorVolumeRegression, PerChannelComparisonSeesWhatLuminanceMisses)
{
  // Pure blue and a dark red of the same luminance: ITK's luminance reading cannot tell them
  // apart, the per-channel comparison used for color baselines must.
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;
  const unsigned char blue[3] = { 0, 0, 255 }, darkRed[3] = { 87, 0, 0 };
  auto make = [](const unsigned char c[3]) {
    auto image = RGBImage::New();
    image->SetRegions(RGBImage::SizeType{ { 8, 8 } });
    image->Allocate();
    image->FillBuffer(itk::RGBPixel<unsigned char>(c));
    return image;
  };
  const std::string a = ColorVolumeTest::OutputDir() + "/compare_blue.png";
  const std::string b = ColorVolumeTest::OutputDir() + "/compare_darkred.png";
  ColorVolumeTest::WriteImage(make(blue).GetPointer(), a);
  ColorVolumeTest::WriteImage(make(darkRed).GetPointer(), b);
  // The trap: read as luminance, both are the same gray (within one code).
  auto la = ColorVolumeTest::ReadImage<itk::Image<unsigned char, 2>>(a);
  auto lb = ColorVolumeTest::ReadImage<itk::Image<unsigned char, 2>>(b);
  EXPECT_LE(std::abs(int(la->GetPixel({ { 3, 3 } })) - int(lb->GetPixel({ { 3, 3 } }))), 1);
  // Per channel: the same file passes, the other color fails on every pixel.
  const auto same = ColorVolumeTest::CompareChannels(a, a, 1.0 / 255);
  EXPECT_TRUE(same.ok) << same.error;
  const auto different = ColorVolumeTest::CompareChannels(a, b, 1.0 / 255);
  EXPECT_FALSE(different.ok);
  EXPECT_TRUE(different.error.empty()) << different.error;
  EXPECT_EQ(different.failures, 64u);
  EXPECT_NEAR(different.maxError, 1.0, 1e-6);
}
