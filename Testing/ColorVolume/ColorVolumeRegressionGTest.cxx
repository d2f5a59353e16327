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
#include "itkColorDistanceGradientFilter.h"
#include "itkExtractImageFilter.h"
#include "itkIntensityWindowingImageFilter.h"
#include "itkPhotographicFeatureImageFilter.h"
#include "itkTestingComparisonImageFilter.h"
#include "itkVectorMagnitudeImageFilter.h"

#include "ColorVolumeTestHelpers.h"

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

using TF = itk::PhotographicTransferFunctionEnums::TransferFunction;
namespace P = itk::PhotographicTransferFunction;

/** The paper's Fig. 2, 6 and 8 features: L*, u*, v*, the RGB and L*u*v* gradient magnitudes and
 * the L*u*v* eq. 18 opacity. */
const std::vector<TF> Features = { TF::L, TF::U, TF::V, TF::RGBGradient, TF::LuvGradient, TF::LuvDot18 };

template <unsigned int D>
typename itk::Image<float, D>::Pointer
Feature(const itk::Image<itk::RGBPixel<unsigned char>, D> * rgb,
        TF tf,
        const itk::ColorProfile & profile = itk::ColorProfile::SRGB())
{
  auto filter = itk::PhotographicFeatureImageFilter<itk::Image<itk::RGBPixel<unsigned char>, D>>::New();
  filter->SetInput(rgb);
  filter->SetTransferFunction(tf);
  filter->SetProfile(profile);
  filter->Update();
  typename itk::Image<float, D>::Pointer out = filter->GetOutput();
  out->DisconnectPipeline();
  return out;
}

/** \a feature of \a tf through its fixed display window to TPixel's full range. */
template <typename TPixel, unsigned int D>
typename itk::Image<TPixel, D>::Pointer
Quantize(const itk::Image<float, D> * feature, TF tf)
{
  auto window = itk::IntensityWindowingImageFilter<itk::Image<float, D>, itk::Image<TPixel, D>>::New();
  window->SetInput(feature);
  window->SetWindowMinimum(0.0f);
  window->SetWindowMaximum(static_cast<float>(P::DisplayWindow(tf)));
  window->SetOutputMinimum(0);
  window->SetOutputMaximum(std::numeric_limits<TPixel>::max());
  window->Update();
  typename itk::Image<TPixel, D>::Pointer out = window->GetOutput();
  out->DisconnectPipeline();
  return out;
}

/** The neighbouring variant of each feature, for the negative controls: the paper's NTSC profile
 * instead of sRGB (components, L*u*v* gradient), eq. 17 instead of 18, or RGB with its blue
 * channel weighted 0.9. */
template <unsigned int D>
typename itk::Image<float, D>::Pointer
Variant(const itk::Image<itk::RGBPixel<unsigned char>, D> * rgb, TF tf)
{
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, D>;
  using GradientImage = itk::Image<itk::Vector<float, D>, D>;
  using FloatImage = itk::Image<float, D>;
  if (tf == TF::LuvDot18)
  {
    return Feature<D>(rgb, TF::LuvDot17);
  }
  if (tf != TF::RGBGradient)
  {
    return Feature<D>(rgb, tf, itk::ColorProfile::NTSC1953());
  }
  auto rgbGradient = itk::ColorDistanceGradientFilter<RGBImage, GradientImage>::New();
  rgbGradient->SetInput(rgb);
  const double w[3] = { 1.0, 1.0, 0.9 };
  rgbGradient->SetChannelWeights(itk::FixedArray<double, 3>(w));
  auto magnitude = itk::VectorMagnitudeImageFilter<GradientImage, FloatImage>::New();
  magnitude->SetInput(rgbGradient->GetOutput());
  magnitude->Update();
  return magnitude->GetOutput();
}
} // namespace

TEST(ColorVolumeRegression, VisibleWomanHeadSlice2D)
{
  COLORVOL_REQUIRE_DATA(path, "visible-woman/VisibleWomanHeadSlice.png");
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;
  using Image16 = itk::Image<unsigned short, 2>;
  auto rgb = ColorVolumeTest::ReadImage<RGBImage>(path);
  constexpr double tolerance = 2.0; // 16-bit codes: 3e-5 of each window
  for (const TF tf : Features)
  {
    const std::string name = "VisibleWomanHeadSlice_" + P::FeatureName(tf) + ".png";
    auto actual = Quantize<unsigned short, 2>(Feature<2>(rgb, tf).GetPointer(), tf);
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
    auto other = Quantize<unsigned short, 2>(Variant<2>(rgb, tf).GetPointer(), tf);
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
  for (const TF tf : Features)
  {
    const auto feature = Feature<3>(rgb, tf);
    const std::string name = "VHFColor_" + P::FeatureName(tf) + ".mha";
    const double tolerance = 1e-4 * P::DisplayWindow(tf);
    ColorVolumeTest::WriteImage(feature.GetPointer(), ColorVolumeTest::OutputDir() + "/" + name);
    // A preview of the middle slice, for looking at.
    {
      auto extract = itk::ExtractImageFilter<FloatImage, itk::Image<float, 2>>::New();
      auto region = feature->GetLargestPossibleRegion();
      region.SetIndex(2, region.GetSize(2) / 2);
      region.SetSize(2, 0);
      extract->SetInput(feature);
      extract->SetExtractionRegion(region);
      extract->SetDirectionCollapseToIdentity();
      extract->Update();
      ColorVolumeTest::WriteImage(Quantize<unsigned char, 2>(extract->GetOutput(), tf).GetPointer(),
                                  ColorVolumeTest::OutputDir() + "/VHFColor_" + P::FeatureName(tf) + "_slice5.png");
    }
    const std::string baselinePath = ColorVolumeTest::BaselineDir() + "/" + name;
    if (Regenerating())
    {
      ColorVolumeTest::WriteImage(feature.GetPointer(), baselinePath);
      continue;
    }
    ASSERT_TRUE(ColorVolumeTest::FileExists(baselinePath)) << baselinePath;
    auto baseline = ColorVolumeTest::ReadImage<FloatImage>(baselinePath);
    EXPECT_EQ(CountDifferences(baseline.GetPointer(), feature.GetPointer(), tolerance), 0u) << name;

    auto perturbed = PerturbOnePixel(feature.GetPointer(), 3 * tolerance);
    EXPECT_EQ(CountDifferences(baseline.GetPointer(), perturbed.GetPointer(), tolerance), 1u) << name;
    EXPECT_GT(CountDifferences(baseline.GetPointer(), Variant<3>(rgb, tf).GetPointer(), tolerance), 100u)
      << name << ": the variant passed the comparison";
  }
}
