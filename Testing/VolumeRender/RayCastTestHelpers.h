/*=========================================================================
 *
 *  ColorVol tests: what the ray caster's tests share: the caster on float color, analytic
 *  phantoms, and small checks of a rendering.
 *
 *=========================================================================*/
#ifndef RayCastTestHelpers_h
#define RayCastTestHelpers_h

#include "itkColorVolumeRayCastImageFilter.h"
#include "itkImageRegionIteratorWithIndex.h"

#include <cmath>
#include <functional>
#include <limits>

namespace RayCastTest
{
using ColorF = itk::RGBPixel<float>;
using ColorImage = itk::Image<ColorF, 3>;
using AlphaImage = itk::Image<float, 3>;
using RGBAF = itk::RGBAPixel<float>;
using OutImage = itk::Image<RGBAF, 2>;
using Caster = itk::ColorVolumeRayCastImageFilter<ColorImage, AlphaImage, OutImage>;
using View = itk::ColorVolumeRayCastImageFilterEnums::View;
using Projection = itk::ColorVolumeRayCastImageFilterEnums::Projection;
using CellFacePieces = itk::ColorVolumeRayCastImageFilterEnums::CellFacePieces;
using Vec = itk::Vector<double, 3>;

inline Vec
V(double x, double y, double z)
{
  Vec v;
  v[0] = x;
  v[1] = y;
  v[2] = z;
  return v;
}

struct Phantom
{
  ColorImage::Pointer color;
  AlphaImage::Pointer alpha;
};

inline Phantom
MakePhantom(const itk::Size<3> & size,
            const Vec & spacing,
            const std::function<void(const itk::Index<3> &, ColorF &, float &)> & f)
{
  Phantom p;
  p.color = ColorImage::New();
  p.alpha = AlphaImage::New();
  for (auto * image : { static_cast<itk::ImageBase<3> *>(p.color.GetPointer()),
                        static_cast<itk::ImageBase<3> *>(p.alpha.GetPointer()) })
  {
    image->SetRegions(size);
    double s[3] = { spacing[0], spacing[1], spacing[2] };
    image->SetSpacing(s);
  }
  p.color->Allocate();
  p.alpha->Allocate();
  itk::ImageRegionIteratorWithIndex<ColorImage> c(p.color, p.color->GetBufferedRegion());
  itk::ImageRegionIteratorWithIndex<AlphaImage> a(p.alpha, p.alpha->GetBufferedRegion());
  for (; !c.IsAtEnd(); ++c, ++a)
  {
    ColorF col;
    float al = 0;
    f(c.GetIndex(), col, al);
    c.Set(col);
    a.Set(al);
  }
  return p;
}

inline ColorF
Color(float r, float g, float b)
{
  ColorF c;
  c[0] = r;
  c[1] = g;
  c[2] = b;
  return c;
}

inline Caster::Pointer
MakeCaster(const Phantom & p, unsigned int size = 33)
{
  auto caster = Caster::New();
  caster->SetColorImage(p.color);
  caster->SetOpacityImage(p.alpha);
  caster->SetOutputSize({ { size, size } });
  caster->SetEarlyRayTerminationThreshold(1.0);
  return caster;
}

/** Length of the ray through the centre of a box [0, extent] along unit direction \a d. */
inline double
PathThroughBox(const double extent[3], const Vec & d)
{
  double t = std::numeric_limits<double>::max();
  for (int k = 0; k < 3; ++k)
  {
    if (d[k] != 0.0)
    {
      t = std::min(t, 0.5 * extent[k] / std::abs(d[k]));
    }
  }
  return 2.0 * t;
}

inline RGBAF
Center(const OutImage * image)
{
  const auto size = image->GetLargestPossibleRegion().GetSize();
  return image->GetPixel({ { itk::IndexValueType(size[0] / 2), itk::IndexValueType(size[1] / 2) } });
}

inline bool
AllFinite(const OutImage * image)
{
  const RGBAF * p = image->GetBufferPointer();
  for (size_t i = 0; i < image->GetBufferedRegion().GetNumberOfPixels(); ++i)
  {
    for (int c = 0; c < 4; ++c)
    {
      if (!std::isfinite(p[i][c]))
      {
        return false;
      }
    }
  }
  return true;
}
} // namespace RayCastTest

#endif
