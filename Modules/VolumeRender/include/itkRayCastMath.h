/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastMath_h
#define itkRayCastMath_h

#include "itkColorVolumeDispatch.h"

#include <algorithm>
#include <cmath>
#if defined(__SSE__)
#  include <xmmintrin.h>
#endif

namespace itk
{
/** The parts of ColorVolumeRayCastImageFilter, one concern per header (camera, voxel records,
 * empty-space map, lighting, the marches); this one holds the small vector math they share.
 * \ingroup VolumeRender
 */
namespace RayCastDetail
{
inline double
Dot(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

inline void
Cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/** Scales \a a to unit length (a zero vector stays zero); returns its length. */
inline double
Normalize(double a[3])
{
  const double n = std::sqrt(Dot(a, a));
  if (n > 0.0)
  {
    a[0] /= n;
    a[1] /= n;
    a[2] /= n;
  }
  return n;
}

inline void
MatVec(const double m[3][3], const double v[3], double out[3])
{
  for (int r = 0; r < 3; ++r)
  {
    out[r] = m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2];
  }
}

/** Clips [t0, t1] to the slab lo <= o + t d <= hi of one axis (\a inverse = 1 / d); false when
 * empty. Axis-parallel rays (d = 0) are inside or outside as a whole: no division by zero. */
inline bool
ClipSlab(double o, double d, double inverse, double lo, double hi, double & t0, double & t1)
{
  if (d == 0.0)
  {
    return o >= lo && o <= hi;
  }
  double a = (lo - o) * inverse;
  double b = (hi - o) * inverse;
  if (a > b)
  {
    std::swap(a, b);
  }
  t0 = std::max(t0, a);
  t1 = std::min(t1, b);
  return t0 <= t1;
}

/** Four and eight floats (GCC/Clang vector extension), and four square roots (SSE where there is
 * SSE). */
using Float4 = float __attribute__((vector_size(16)));
using Float8 = float __attribute__((vector_size(32)));

ITK_COLORVOLUME_ALWAYS_INLINE Float4
Sqrt4(Float4 x)
{
#if defined(__SSE__)
  return _mm_sqrt_ps(x);
#else
  return Float4{ std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3]) };
#endif
}
} // namespace RayCastDetail
} // end namespace itk

#endif
