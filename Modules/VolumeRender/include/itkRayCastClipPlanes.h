/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastClipPlanes_h
#define itkRayCastClipPlanes_h

#include "itkRayCastCamera.h"

#include <algorithm>

namespace itk
{
namespace RayCastDetail
{
/** Up to seven clip planes in continuous index space (the filter's six and its cut-away), each
 * keeping the half-space n . p + c >= 0. */
struct RayCastClipPlanes
{
  static constexpr unsigned int Maximum = 7;
  double planes[Maximum][4]{};
  unsigned int count{ 0 };

  void
  Clear()
  {
    count = 0;
  }

  /** Adds the physical plane through \a point keeping the half-space \a normal points into:
   * n . (M p + o - q) >= 0  <=>  (M^T n) . p + n . (o - q) >= 0 in index space. */
  void
  Add(const double point[3], const double normal[3], const RayCastCamera & camera)
  {
    double n[3] = { normal[0], normal[1], normal[2] };
    Normalize(n);
    double * plane = planes[count++];
    for (int c = 0; c < 3; ++c)
    {
      plane[c] =
        camera.indexToPhysical[0][c] * n[0] + camera.indexToPhysical[1][c] * n[1] + camera.indexToPhysical[2][c] * n[2];
    }
    plane[3] = n[0] * (camera.origin[0] - point[0]) + n[1] * (camera.origin[1] - point[1]) +
               n[2] * (camera.origin[2] - point[2]);
  }

  bool
  Inside(const double p[3]) const
  {
    for (unsigned int i = 0; i < count; ++i)
    {
      const double * q = planes[i];
      if (q[0] * p[0] + q[1] * p[1] + q[2] * p[2] + q[3] < 0.0)
      {
        return false;
      }
    }
    return true;
  }

  /** Clips [t0, t1] of the ray o + t d to every plane; false when the ray misses one as a whole
   * (parallel to it, outside). */
  ITK_COLORVOLUME_ALWAYS_INLINE bool
  Clip(const double o[3], const double d[3], double & t0, double & t1) const
  {
    for (unsigned int i = 0; i < count; ++i)
    {
      const double * q = planes[i];
      const double a = q[0] * o[0] + q[1] * o[1] + q[2] * o[2] + q[3];
      const double b = q[0] * d[0] + q[1] * d[1] + q[2] * d[2];
      if (b == 0.0)
      {
        if (a < 0.0)
        {
          return false;
        }
      }
      else if (b > 0.0)
      {
        t0 = std::max(t0, -a / b);
      }
      else
      {
        t1 = std::min(t1, -a / b);
      }
    }
    return true;
  }
};
} // namespace RayCastDetail
} // end namespace itk

#endif
