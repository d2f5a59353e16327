/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastCamera_h
#define itkRayCastCamera_h

#include "itkIndex.h"
#include "itkMath.h"
#include "itkRayCastMath.h"

#include <algorithm>
#include <cmath>

namespace itk
{
namespace RayCastDetail
{
/** What places the camera: the filter's camera parameters, in physical space. */
struct RayCastView
{
  double direction[3]{ 0.0, 1.0, 0.0 }; // the direction the camera looks
  double up[3]{ 0.0, 0.0, 1.0 };
  bool useFocalPoint{ false }; // otherwise the centre of the volume
  double focalPoint[3]{};
  double distance{ 0.0 }; // focal point to eye, mm; 0: just outside the bounding sphere
  double angle{ 30.0 };   // perspective, degrees, vertical
  double zoom{ 1.0 };
  bool perspective{ false };
  SizeValueType width{ 512 };
  SizeValueType height{ 512 };
};

/** The volume's geometry and the camera: continuous index (relative to the largest region's
 * start) to physical and back, the camera frame (forward, right = forward x up, up = right x
 * forward), the eye and the image plane. The default framing fits the whole volume's voxel
 * centres into the image with 5% margin, so that a crop or a cut-away keeps the same camera. */
struct RayCastCamera
{
  double indexToPhysical[3][3]{}; // direction * spacing
  double physicalToIndex[3][3]{};
  double origin[3]{}; // the largest region's first voxel, physical
  long volumeHi[3]{}; // the largest region's last index, relative to its start
  double right[3]{}, up[3]{}, forward[3]{};
  double eye[3]{};
  double pixelSize{ 1.0 }; // mm (orthographic) or tan-units (perspective) per pixel
  bool perspective{ false };
  SizeValueType width{ 1 }, height{ 1 };

  /** The geometry of \a image (its largest region, spacing, origin and direction). */
  template <typename TImage>
  void
  SetGeometry(const TImage * image)
  {
    const auto largest = image->GetLargestPossibleRegion();
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        indexToPhysical[r][c] = image->GetDirection()(r, c) * image->GetSpacing()[c];
      }
    }
    typename TImage::PointType first;
    image->TransformIndexToPhysicalPoint(largest.GetIndex(), first);
    for (unsigned int k = 0; k < 3; ++k)
    {
      origin[k] = first[k];
    }
    const auto & inverse = image->GetInverseDirection();
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        physicalToIndex[r][c] = inverse(r, c) / image->GetSpacing()[r];
      }
    }
    for (unsigned int k = 0; k < 3; ++k)
    {
      volumeHi[k] = static_cast<long>(largest.GetSize(k)) - 1;
    }
  }

  /** The camera frame, eye and pixel size for \a view (after SetGeometry). */
  void
  Frame(const RayCastView & view)
  {
    perspective = view.perspective;
    width = view.width;
    height = view.height;
    for (unsigned int k = 0; k < 3; ++k)
    {
      forward[k] = view.direction[k];
      up[k] = view.up[k];
    }
    Normalize(forward);
    Cross(forward, up, right);
    Normalize(right);
    Cross(right, forward, up);

    // The framed box: the whole volume's voxel centres, and its bounding sphere.
    double corners[8][3];
    double center[3] = { 0, 0, 0 };
    for (int c = 0; c < 8; ++c)
    {
      const double p[3] = { double((c & 1) ? volumeHi[0] : 0),
                            double((c & 2) ? volumeHi[1] : 0),
                            double((c & 4) ? volumeHi[2] : 0) };
      MatVec(indexToPhysical, p, corners[c]);
      for (int k = 0; k < 3; ++k)
      {
        corners[c][k] += origin[k];
        center[k] += corners[c][k] / 8.0;
      }
    }
    double focal[3] = { center[0], center[1], center[2] };
    if (view.useFocalPoint)
    {
      for (int k = 0; k < 3; ++k)
      {
        focal[k] = view.focalPoint[k];
      }
    }
    double radius = 0, hx = 0, hy = 0;
    for (int c = 0; c < 8; ++c)
    {
      const double rel[3] = { corners[c][0] - focal[0], corners[c][1] - focal[1], corners[c][2] - focal[2] };
      radius = std::max(radius, std::sqrt(Dot(rel, rel)));
      hx = std::max(hx, std::abs(Dot(rel, right)));
      hy = std::max(hy, std::abs(Dot(rel, up)));
    }
    radius = std::max(radius, 1e-6);
    const double W = double(width), H = double(height);
    double distance = view.distance;
    if (!perspective)
    {
      if (!(distance > 0.0))
      {
        distance = 1.01 * radius + 1e-3;
      }
      pixelSize = 1.05 * std::max({ 2.0 * hx / W, 2.0 * hy / H, 1e-9 }) / view.zoom;
    }
    else
    {
      const double half = 0.5 * view.angle * itk::Math::pi / 180.0;
      if (!(distance > 0.0))
      {
        distance = 1.05 * radius / std::sin(half);
      }
      pixelSize = 2.0 * std::tan(half) / H / view.zoom;
    }
    for (int k = 0; k < 3; ++k)
    {
      eye[k] = focal[k] - distance * forward[k];
    }
  }

  /** The ray of \a pixel: its direction \a dir in physical space (unit length) and, in continuous
   * index space, p(t) = o + t d with t in mm along the ray. */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  PixelRay(const Index<2> & pixel, double dir[3], double o[3], double d[3]) const
  {
    const double x = (double(pixel[0]) - 0.5 * (double(width) - 1.0)) * pixelSize;
    const double y = (0.5 * (double(height) - 1.0) - double(pixel[1])) * pixelSize;
    double start[3];
    if (!perspective)
    {
      for (int k = 0; k < 3; ++k)
      {
        start[k] = eye[k] + x * right[k] + y * up[k];
        dir[k] = forward[k];
      }
    }
    else
    {
      for (int k = 0; k < 3; ++k)
      {
        start[k] = eye[k];
        dir[k] = forward[k] + x * right[k] + y * up[k];
      }
      Normalize(dir);
    }
    const double rel[3] = { start[0] - origin[0], start[1] - origin[1], start[2] - origin[2] };
    MatVec(physicalToIndex, rel, o);
    MatVec(physicalToIndex, dir, d);
  }

  /** Where the physical \a point projects in the image (continuous pixel index); false when it
   * lies behind the eye of a perspective camera. */
  bool
  Project(const double point[3], double pixel[2]) const
  {
    const double rel[3] = { point[0] - eye[0], point[1] - eye[1], point[2] - eye[2] };
    const double depth = Dot(rel, forward);
    double x = Dot(rel, right), y = Dot(rel, up);
    if (perspective)
    {
      if (!(depth > 0.0))
      {
        return false;
      }
      x /= depth;
      y /= depth;
    }
    pixel[0] = x / pixelSize + 0.5 * (double(width) - 1.0);
    pixel[1] = 0.5 * (double(height) - 1.0) - y / pixelSize;
    return depth > 0.0 || !perspective;
  }

  /** Whether the eye lies within the voxels \a lo to \a hi (indices relative to the largest
   * region's start, each voxel reaching half a voxel beyond its centre). */
  bool
  EyeInside(const long lo[3], const long hi[3]) const
  {
    const double rel[3] = { eye[0] - origin[0], eye[1] - origin[1], eye[2] - origin[2] };
    double index[3];
    MatVec(physicalToIndex, rel, index);
    for (int k = 0; k < 3; ++k)
    {
      if (!(index[k] >= double(lo[k]) - 0.5 && index[k] <= double(hi[k]) + 0.5))
      {
        return false;
      }
    }
    return true;
  }

  /** One pixel to the right, in index space: exact for orthographic views, the direction rays
   * move in from pixel to pixel for perspective ones. */
  void
  PixelAcross(double across[3]) const
  {
    const double pixelRight[3] = { pixelSize * right[0], pixelSize * right[1], pixelSize * right[2] };
    MatVec(physicalToIndex, pixelRight, across);
  }
};
} // namespace RayCastDetail
} // end namespace itk

#endif
