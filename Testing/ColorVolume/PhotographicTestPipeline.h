/*=========================================================================
 *
 *  ColorVol tests: the photographic filters written out as separate filters, the reference the
 *  composite filters must match bit for bit.
 *
 *=========================================================================*/
#ifndef PhotographicTestPipeline_h
#define PhotographicTestPipeline_h

#include "itkColorDistanceGradientFilter.h"
#include "itkComponentOpacityImageFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkPhotographicTransferFunction.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkVectorMagnitudeImageFilter.h"

#include "ColorVolumeTestHelpers.h"

namespace PhotographicTest
{
using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;
using LuvImage = itk::Image<itk::Vector<float, 3>, 3>;
using GradientImage = itk::Image<itk::Vector<float, 3>, 3>;
using FloatImage = itk::Image<float, 3>;
using TF = itk::PhotographicTransferFunctionEnums::TransferFunction;

/** The feature of \a tf by the separate filters (and the gradient it came from, if any). */
inline FloatImage::Pointer
SeparateFeature(const RGBImage * rgb, TF tf, GradientImage::Pointer * gradientOut = nullptr)
{
  namespace P = itk::PhotographicTransferFunction;
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(rgb);
  itk::ImageSource<FloatImage>::Pointer feature;
  itk::ImageSource<GradientImage>::Pointer gradient;
  if (!P::UsesGradient(tf))
  {
    auto component = itk::ComponentOpacityImageFilter<LuvImage, FloatImage>::New();
    component->SetInput(luv->GetOutput());
    component->SetComponent(tf == TF::L ? 0 : tf == TF::U ? 1 : 2);
    component->SetWindowToProfileGamut();
    feature = component;
  }
  else
  {
    if (P::UsesRGBGradient(tf))
    {
      auto g = itk::ColorDistanceGradientFilter<RGBImage, GradientImage>::New();
      g->SetInput(rgb);
      gradient = g;
    }
    else
    {
      auto g = itk::ColorDistanceGradientFilter<LuvImage, GradientImage>::New();
      g->SetInput(luv->GetOutput());
      gradient = g;
    }
    if (!P::UsesDotProducts(tf))
    {
      auto magnitude = itk::VectorMagnitudeImageFilter<GradientImage, FloatImage>::New();
      magnitude->SetInput(gradient->GetOutput());
      feature = magnitude;
    }
    else
    {
      using Mode = itk::GradientDotOpacityFilterEnums::Mode;
      auto dot = itk::GradientDotOpacityFilter<GradientImage, FloatImage>::New();
      dot->SetInput(gradient->GetOutput());
      const unsigned int eq = P::DotEquation(tf);
      dot->SetMode(eq == 16   ? Mode::AngularDifference
                   : eq == 17 ? Mode::WeightedAngularDifference
                              : Mode::WeightedAlignment);
      feature = dot;
    }
  }
  feature->Update();
  FloatImage::Pointer out = feature->GetOutput();
  out->DisconnectPipeline();
  if (gradientOut && gradient)
  {
    *gradientOut = gradient->GetOutput();
    (*gradientOut)->DisconnectPipeline();
  }
  return out;
}

/** A textured phantom with its blue medium, small enough for every transfer function. */
inline RGBImage::Pointer
Phantom()
{
  auto source = itk::PhotographicPhantomImageSource<RGBImage>::New();
  source->SetSize({ { 40, 36, 12 } });
  source->Update();
  RGBImage::Pointer image = source->GetOutput();
  image->DisconnectPipeline();
  return image;
}
} // namespace PhotographicTest

#endif
