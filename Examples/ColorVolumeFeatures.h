/*=========================================================================
 *
 *  ColorVol: the paper's per-voxel feature images (Fig. 2, 6, 8) as one small pipeline,
 *  shared by the example program and the regression tests.
 *
 *=========================================================================*/
#ifndef ColorVolumeFeatures_h
#define ColorVolumeFeatures_h

#include "itkColorDistanceGradientFilter.h"
#include "itkComponentOpacityImageFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkIntensityWindowingImageFilter.h"
#include "itkRGBPixel.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkVectorMagnitudeImageFilter.h"

#include <string>
#include <vector>

namespace ColorVolumeFeatures
{

/** One named feature image with its fixed display window (for 8/16-bit renderings). */
template <unsigned int D>
struct Feature
{
  std::string name;
  std::string description;
  double windowMaximum; // display window is [0, windowMaximum]
  typename itk::Image<float, D>::Pointer image;
};

/** The fixed display windows of the features (documented in the README). */
constexpr double ComponentWindow = 1.0;     // component opacities are already in [0, 1]
constexpr double RGBGradientWindow = 256.0; // 8-bit RGB distance; larger gradients saturate
constexpr double LuvGradientWindow = 128.0; // dE*uv; larger gradients saturate

/** L*, u*, v* component opacities (fixed windows: L* [0, 100], u* and v* the sRGB gamut), the RGB
 * and L*u*v* color distance gradient magnitudes (eq. 14, 15) and the L*u*v* gradient dot opacity
 * (eq. 18), all float images on the input's grid. */
template <unsigned int D>
std::vector<Feature<D>>
Compute(const itk::Image<itk::RGBPixel<unsigned char>, D> * rgb,
        const itk::ColorProfile & profile = itk::ColorProfile::SRGB())
{
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, D>;
  using LuvImage = itk::Image<itk::Vector<float, 3>, D>;
  using FloatImage = itk::Image<float, D>;
  using GradientImage = itk::Image<itk::Vector<float, D>, D>;

  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(rgb);
  luv->SetProfile(profile);

  std::vector<Feature<D>> features;
  const char * names[3] = { "L", "u", "v" };
  const char * descriptions[3] = { "L* component, window [0, 100] (Fig. 2b)",
                                   "u* component, window = profile gamut (Fig. 2c)",
                                   "v* component, window = profile gamut (Fig. 2d)" };
  for (unsigned int k = 0; k < 3; ++k)
  {
    auto component = itk::ComponentOpacityImageFilter<LuvImage, FloatImage>::New();
    component->SetInput(luv->GetOutput());
    component->SetComponent(k);
    component->SetWindowToProfileGamut(profile);
    component->Update();
    features.push_back({ names[k], descriptions[k], ComponentWindow, component->GetOutput() });
  }

  auto rgbGradient = itk::ColorDistanceGradientFilter<RGBImage, GradientImage>::New();
  rgbGradient->SetInput(rgb);
  auto rgbMagnitude = itk::VectorMagnitudeImageFilter<GradientImage, FloatImage>::New();
  rgbMagnitude->SetInput(rgbGradient->GetOutput());
  rgbMagnitude->Update();
  features.push_back({ "rgb_gradient_magnitude",
                       "RGB color distance gradient magnitude, eq. 14 (Fig. 6a)",
                       RGBGradientWindow,
                       rgbMagnitude->GetOutput() });

  auto luvGradient = itk::ColorDistanceGradientFilter<LuvImage, GradientImage>::New();
  luvGradient->SetInput(luv->GetOutput());
  auto luvMagnitude = itk::VectorMagnitudeImageFilter<GradientImage, FloatImage>::New();
  luvMagnitude->SetInput(luvGradient->GetOutput());
  luvMagnitude->Update();
  features.push_back({ "luv_gradient_magnitude",
                       "L*u*v* color distance gradient magnitude, eq. 15 (Fig. 6b)",
                       LuvGradientWindow,
                       luvMagnitude->GetOutput() });

  auto dot = itk::GradientDotOpacityFilter<GradientImage, FloatImage>::New();
  dot->SetInput(luvGradient->GetOutput());
  dot->SetMode(itk::GradientDotOpacityFilterEnums::Mode::WeightedAlignment);
  dot->Update();
  features.push_back(
    { "luv_dot_eq18", "L*u*v* gradient dot product opacity, eq. 18 (Fig. 8b)", LuvGradientWindow, dot->GetOutput() });

  for (auto & f : features)
  {
    f.image->DisconnectPipeline();
  }
  return features;
}

/** A feature mapped through its fixed display window [0, windowMaximum] to TPixel's full range. */
template <typename TPixel, unsigned int D>
typename itk::Image<TPixel, D>::Pointer
Quantize(const Feature<D> & feature)
{
  auto window = itk::IntensityWindowingImageFilter<itk::Image<float, D>, itk::Image<TPixel, D>>::New();
  window->SetInput(feature.image);
  window->SetWindowMinimum(0.0f);
  window->SetWindowMaximum(static_cast<float>(feature.windowMaximum));
  window->SetOutputMinimum(0);
  window->SetOutputMaximum(std::numeric_limits<TPixel>::max());
  window->Update();
  typename itk::Image<TPixel, D>::Pointer out = window->GetOutput();
  out->DisconnectPipeline();
  return out;
}

} // namespace ColorVolumeFeatures

#endif
