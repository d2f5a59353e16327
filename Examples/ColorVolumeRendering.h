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
#include "itkGradientDotOpacityFilter.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkImageSeriesReader.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkVectorMagnitudeImageFilter.h"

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

/** A small built-in stand-in for a photographic volume, used where the shared data is absent: a
 * head-sized ellipsoid (skin-colored shell, pale fat, red muscle, off-white bone ring) on the
 * white background of the real stack, 1.32 x 1.32 x 5 mm voxels, LPS. */
inline RGBImage::Pointer
MakeBuiltInPhantom()
{
  auto image = RGBImage::New();
  image->SetRegions(itk::Size<3>{ { 128, 160, 30 } });
  const double spacing[3] = { 1.32, 1.32, 5.0 };
  image->SetSpacing(spacing);
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<RGBImage> it(image, image->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto i = it.GetIndex();
    const double x = (i[0] - 63.5) / 55.0, y = (i[1] - 79.5) / 70.0, z = (i[2] - 14.5) / 14.0;
    const double r = std::sqrt(x * x + y * y + z * z);
    unsigned char c[3] = { 255, 255, 255 };
    if (r < 1.0)
    {
      const bool stripe = ((i[0] + 2 * i[1]) / 4) % 2 == 0; // oriented fibre texture
      const unsigned char skin[3] = { 196, 150, 120 }, fat[3] = { 232, 214, 150 }, bone[3] = { 236, 230, 214 },
                          muscle[3] = { 150, 40, 35 }, muscle2[3] = { 120, 30, 30 };
      const unsigned char * m = r > 0.94 ? skin : r > 0.85 ? fat : r > 0.75 ? bone : stripe ? muscle : muscle2;
      c[0] = m[0], c[1] = m[1], c[2] = m[2];
    }
    it.Set(itk::RGBPixel<unsigned char>(c));
  }
  return image;
}

/** The bounding box of the voxels that are not background (any channel below \a level of white),
 * padded by \a margin: the head without the white frame around it. */
inline RGBImage::RegionType
ForegroundRegion(const RGBImage * image, unsigned char level = 235, int margin = 3)
{
  const auto largest = image->GetLargestPossibleRegion();
  itk::Index<3> lo = largest.GetUpperIndex(), hi = largest.GetIndex();
  itk::ImageRegionConstIteratorWithIndex<RGBImage> it(image, largest);
  for (; !it.IsAtEnd(); ++it)
  {
    const auto p = it.Get();
    if (p[0] < level || p[1] < level || p[2] < level)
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

/** Opacity for rendering: the L*u*v* feature through eq. 13 (scale, exponent), made transparent
 * where the color is within \a backgroundTolerance dE*uv of the white background. */
inline FloatImage::Pointer
Opacity(const RGBImage * rgb, OpacityKind kind, double scale, double exponent, double backgroundTolerance = 12.0)
{
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(rgb);
  auto gradient = itk::ColorDistanceGradientFilter<LuvImage, GradientImage>::New();
  gradient->SetInput(luv->GetOutput());
  itk::ImageSource<FloatImage>::Pointer feature;
  if (kind == OpacityKind::LuvGradientMagnitude)
  {
    auto magnitude = itk::VectorMagnitudeImageFilter<GradientImage, FloatImage>::New();
    magnitude->SetInput(gradient->GetOutput());
    feature = magnitude;
  }
  else
  {
    auto dot = itk::GradientDotOpacityFilter<GradientImage, FloatImage>::New();
    dot->SetInput(gradient->GetOutput());
    feature = dot;
  }
  auto transfer = itk::OpacityTransferImageFilter<FloatImage>::New();
  transfer->SetInput(feature->GetOutput());
  transfer->SetScale(scale);
  transfer->SetExponent(exponent);
  // The white background becomes transparent (the photograph has no opacity of its own).
  using MaskFilter = itk::BinaryGeneratorImageFilter<LuvImage, FloatImage, FloatImage>;
  auto mask = MaskFilter::New();
  const double tol2 = backgroundTolerance * backgroundTolerance;
  mask->SetFunctor([tol2](const itk::Vector<float, 3> & c, const float & a) -> float {
    const double dL = double(c[0]) - 100.0, du = c[1], dv = c[2];
    return (dL * dL + du * du + dv * dv) < tol2 ? 0.0f : a;
  });
  mask->SetInput1(luv->GetOutput());
  mask->SetInput2(transfer->GetOutput());
  mask->Update();
  FloatImage::Pointer out = mask->GetOutput();
  out->DisconnectPipeline();
  return out;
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
