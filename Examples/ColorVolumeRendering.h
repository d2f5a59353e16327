/*=========================================================================
 *
 *  ColorVol: the paper's volume renderings (Fig. 10/11 style) of a slice stack, as one small
 *  pipeline shared by the rendering example and the regression tests.
 *
 *=========================================================================*/
#ifndef ColorVolumeRendering_h
#define ColorVolumeRendering_h

#include "itkBinaryGeneratorImageFilter.h"
#include "itkColorDistanceGradientFilter.h"
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkComponentOpacityImageFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkImageSeriesReader.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkVectorMagnitudeImageFilter.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace ColorVolumeRendering
{
using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;
using LuvImage = itk::Image<itk::Vector<float, 3>, 3>;
using GradientImage = itk::Image<itk::Vector<float, 3>, 3>;
using FloatImage = itk::Image<float, 3>;
using RenderImage = itk::Image<itk::RGBAPixel<unsigned char>, 2>;
using Caster = itk::ColorVolumeRayCastImageFilter<RGBImage, FloatImage, RenderImage>;

/** The vhp-head stack: slices first..last (step 5) of \a folder, spacing 1.32 x 1.32 x 5 mm. The
 * photographs look down on the cut surface from above: columns run toward the patient's left, rows
 * toward anterior (the nose is at the bottom of each slice), and the slice number grows toward the
 * feet. Direction diag(1, -1, -1) makes the physical space LPS. */
inline RGBImage::Pointer
ReadHeadStack(const std::string & folder, int first = 1020, int last = 1160, int step = 5)
{
  std::vector<std::string> names;
  for (int n = first; n <= last; n += step)
  {
    names.push_back(folder + "/" + std::to_string(n) + ".jpg");
  }
  auto reader = itk::ImageSeriesReader<RGBImage>::New();
  reader->SetFileNames(names);
  reader->Update();
  RGBImage::Pointer image = reader->GetOutput();
  image->DisconnectPipeline();
  const double spacing[3] = { 1.32, 1.32, 5.0 };
  image->SetSpacing(spacing);
  RGBImage::DirectionType direction;
  direction.SetIdentity();
  direction(1, 1) = -1.0;
  direction(2, 2) = -1.0;
  image->SetDirection(direction);
  return image;
}

/** The built-in stand-in where the shared data is absent: the photographic phantom (skin, fat,
 * muscles with fibres, bone, an organ in blue embedding medium), head-sized, 1.32 x 1.32 x 5 mm. */
inline RGBImage::Pointer
MakeBuiltInPhantom()
{
  auto source = itk::PhotographicPhantomImageSource<RGBImage>::New();
  source->SetSize({ { 160, 128, 30 } });
  itk::PhotographicPhantomImageSource<RGBImage>::SpacingType spacing;
  spacing[0] = 1.32;
  spacing[1] = 1.32;
  spacing[2] = 5.0;
  source->SetSpacing(spacing);
  source->Update();
  RGBImage::Pointer image = source->GetOutput();
  image->DisconnectPipeline();
  return image;
}

/** The phantom's embedding medium, its background. */
inline itk::RGBPixel<unsigned char>
PhantomBackground()
{
  const unsigned char c[3] = { 40, 80, 185 };
  return itk::RGBPixel<unsigned char>(c);
}

inline itk::RGBPixel<unsigned char>
White()
{
  return itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255));
}

/** The bounding box of the voxels farther than \a tolerance (per channel) from the background
 * color, padded by \a margin: the head without the frame around it. */
inline RGBImage::RegionType
ForegroundRegion(const RGBImage * image,
                 const itk::RGBPixel<unsigned char> & background = White(),
                 int tolerance = 20,
                 int margin = 3)
{
  const auto largest = image->GetLargestPossibleRegion();
  itk::Index<3> lo = largest.GetUpperIndex(), hi = largest.GetIndex();
  itk::ImageRegionConstIteratorWithIndex<RGBImage> it(image, largest);
  for (; !it.IsAtEnd(); ++it)
  {
    const auto p = it.Get();
    if (std::abs(int(p[0]) - int(background[0])) > tolerance || std::abs(int(p[1]) - int(background[1])) > tolerance ||
        std::abs(int(p[2]) - int(background[2])) > tolerance)
    {
      for (unsigned int k = 0; k < 3; ++k)
      {
        lo[k] = std::min(lo[k], it.GetIndex()[k]);
        hi[k] = std::max(hi[k], it.GetIndex()[k]);
      }
    }
  }
  RGBImage::RegionType region;
  for (unsigned int k = 0; k < 3; ++k)
  {
    lo[k] -= margin;
    hi[k] += margin;
  }
  region.SetIndex(lo);
  for (unsigned int k = 0; k < 3; ++k)
  {
    region.SetSize(k, static_cast<itk::SizeValueType>(std::max<itk::IndexValueType>(hi[k] - lo[k] + 1, 1)));
  }
  region.Crop(largest);
  return region;
}

/** The sub-volume \a region of \a image (ITK's RegionOfInterestImageFilter). */
inline RGBImage::Pointer
Extract(const RGBImage * image, const RGBImage::RegionType & region)
{
  auto roi = itk::RegionOfInterestImageFilter<RGBImage, RGBImage>::New();
  roi->SetInput(image);
  roi->SetRegionOfInterest(region);
  roi->Update();
  RGBImage::Pointer out = roi->GetOutput();
  out->DisconnectPipeline();
  return out;
}

enum class OpacityKind
{
  LuvGradientMagnitude, // eq. 15
  LuvDotEq18            // eq. 18
};

inline const char *
Name(OpacityKind kind)
{
  return kind == OpacityKind::LuvGradientMagnitude ? "luv_gradient" : "luv_dot_eq18";
}

/** The transfer functions of the paper by name: "L", "u", "v" (component opacities, section 6.1,
 * fixed windows), "rgb-grad", "luv-grad" (eq. 14, 15), "rgb-dot16", "rgb-dot17", "rgb-dot18",
 * "luv-dot16", "luv-dot17", "luv-dot18" (eq. 16-18 on the RGB or L*u*v* color distance gradient). */
inline const std::vector<std::string> &
TransferFunctionNames()
{
  static const std::vector<std::string> names = { "L",         "u",         "v",         "rgb-grad",
                                                  "luv-grad",  "rgb-dot16", "rgb-dot17", "rgb-dot18",
                                                  "luv-dot16", "luv-dot17", "luv-dot18" };
  return names;
}

/** The eq. 13 scale that maps a transfer function's typical range to [0, 1] (components are
 * already in [0, 1]; dE*uv gradients of tissue reach about 40, 8-bit RGB ones about 120). */
inline double
DefaultScale(const std::string & tf)
{
  if (tf == "L" || tf == "u" || tf == "v" || tf == "rgb-dot16" || tf == "luv-dot16")
  {
    return 1.0;
  }
  return tf.rfind("rgb", 0) == 0 ? 1.0 / 120.0 : 1.0 / 40.0;
}

struct OpacityOptions
{
  double scale{ 1.0 / 40.0 };
  double exponent{ 1.0 };
  bool suppressBackground{ true };
  itk::RGBPixel<unsigned char> background{ static_cast<unsigned char>(255) };
  double backgroundTolerance{ 12.0 }; // dE*uv
};

/** Opacity for rendering: the named transfer function's feature through eq. 13 (scale, exponent),
 * made transparent where the color is within backgroundTolerance dE*uv of the background color.
 * \a gradient, when given, receives the color distance gradient the feature was computed from. */
inline FloatImage::Pointer
TransferFunctionOpacity(const RGBImage * rgb,
                        const std::string & tf,
                        const OpacityOptions & options,
                        GradientImage::Pointer * gradientOut = nullptr)
{
  const auto names = TransferFunctionNames();
  if (std::find(names.begin(), names.end(), tf) == names.end())
  {
    throw std::invalid_argument("unknown transfer function '" + tf + "'");
  }
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(rgb);
  itk::ImageSource<FloatImage>::Pointer feature;
  itk::ImageSource<GradientImage>::Pointer gradient;
  if (tf == "L" || tf == "u" || tf == "v")
  {
    auto component = itk::ComponentOpacityImageFilter<LuvImage, FloatImage>::New();
    component->SetInput(luv->GetOutput());
    component->SetComponent(tf == "L" ? 0 : tf == "u" ? 1 : 2);
    component->SetWindowToProfileGamut();
    feature = component;
  }
  else
  {
    if (tf.rfind("rgb", 0) == 0)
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
    if (tf.find("-grad") != std::string::npos)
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
      const char eq = tf.back();
      dot->SetMode(eq == '6'   ? Mode::AngularDifference
                   : eq == '7' ? Mode::WeightedAngularDifference
                               : Mode::WeightedAlignment);
      feature = dot;
    }
  }
  auto transfer = itk::OpacityTransferImageFilter<FloatImage>::New();
  transfer->SetInput(feature->GetOutput());
  transfer->SetScale(options.scale);
  transfer->SetExponent(options.exponent);
  FloatImage::Pointer out;
  if (options.suppressBackground)
  {
    // The background becomes transparent (the photograph has no opacity of its own).
    const auto backgroundLuv =
      itk::Functor::RGBToLuv<itk::RGBPixel<unsigned char>, itk::Vector<float, 3>>()(options.background);
    using MaskFilter = itk::BinaryGeneratorImageFilter<LuvImage, FloatImage, FloatImage>;
    auto mask = MaskFilter::New();
    const double tol2 = options.backgroundTolerance * options.backgroundTolerance;
    mask->SetFunctor([tol2, backgroundLuv](const itk::Vector<float, 3> & c, const float & a) -> float {
      const double dL = double(c[0]) - backgroundLuv[0], du = double(c[1]) - backgroundLuv[1],
                   dv = double(c[2]) - backgroundLuv[2];
      return (dL * dL + du * du + dv * dv) < tol2 ? 0.0f : a;
    });
    mask->SetInput1(luv->GetOutput());
    mask->SetInput2(transfer->GetOutput());
    mask->Update();
    out = mask->GetOutput();
  }
  else
  {
    transfer->Update();
    out = transfer->GetOutput();
  }
  out->DisconnectPipeline();
  if (gradientOut && gradient)
  {
    gradient->Update();
    *gradientOut = gradient->GetOutput();
    (*gradientOut)->DisconnectPipeline();
  }
  return out;
}

/** The two opacities of the head renderings (L*u*v* gradient magnitude, eq. 18). */
inline FloatImage::Pointer
Opacity(const RGBImage * rgb,
        OpacityKind kind,
        double scale,
        double exponent,
        const itk::RGBPixel<unsigned char> & backgroundColor = White(),
        double backgroundTolerance = 12.0)
{
  OpacityOptions options;
  options.scale = scale;
  options.exponent = exponent;
  options.background = backgroundColor;
  options.backgroundTolerance = backgroundTolerance;
  return TransferFunctionOpacity(rgb, kind == OpacityKind::LuvGradientMagnitude ? "luv-grad" : "luv-dot18", options);
}

/** The mean color of the volume's outer faces: the background of a photographic stack. */
inline itk::RGBPixel<unsigned char>
EstimateBackground(const RGBImage * image)
{
  const auto region = image->GetLargestPossibleRegion();
  double sum[3] = { 0, 0, 0 };
  double n = 0;
  itk::ImageRegionConstIteratorWithIndex<RGBImage> it(image, region);
  for (; !it.IsAtEnd(); ++it)
  {
    const auto & i = it.GetIndex();
    bool face = false;
    for (unsigned int k = 0; k < 2; ++k) // the in-plane border of every slice
    {
      face = face || i[k] == region.GetIndex(k) ||
             i[k] == region.GetIndex(k) + static_cast<itk::IndexValueType>(region.GetSize(k)) - 1;
    }
    if (face)
    {
      for (int c = 0; c < 3; ++c)
      {
        sum[c] += it.Get()[c];
      }
      n += 1;
    }
  }
  unsigned char c[3];
  for (int k = 0; k < 3; ++k)
  {
    c[k] = static_cast<unsigned char>(std::lround(n > 0 ? sum[k] / n : 255.0));
  }
  return itk::RGBPixel<unsigned char>(c);
}

/** One of the paper's head renderings: side (from the patient's left) or top view, optionally cut
 * away through the middle (the half toward the camera removed, exposing a sagittal or axial
 * section), headlight shading. */
inline RenderImage::Pointer
Render(const RGBImage * rgb, const FloatImage * opacity, bool top, bool cutAway, unsigned int size)
{
  auto caster = Caster::New();
  caster->SetColorImage(rgb);
  caster->SetOpacityImage(opacity);
  caster->SetView(top ? Caster::ViewEnum::Superior : Caster::ViewEnum::Left);
  caster->SetOutputSize({ { size, size } });
  itk::FixedArray<double, 4> background;
  background.Fill(0.0);
  caster->SetBackground(background);
  if (cutAway)
  {
    const auto region = rgb->GetLargestPossibleRegion();
    itk::ContinuousIndex<double, 3> middle;
    for (unsigned int k = 0; k < 3; ++k)
    {
      middle[k] = region.GetIndex(k) + 0.5 * (region.GetSize(k) - 1.0);
    }
    itk::Point<double, 3> center;
    rgb->TransformContinuousIndexToPhysicalPoint(middle, center);
    caster->AddClipPlane(center, caster->GetViewDirection()); // keeps the half away from the camera
  }
  caster->Update();
  RenderImage::Pointer out = caster->GetOutput();
  out->DisconnectPipeline();
  return out;
}

} // namespace ColorVolumeRendering

#endif
