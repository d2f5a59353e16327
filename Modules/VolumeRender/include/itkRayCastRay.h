/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastRay_h
#define itkRayCastRay_h

#include "itkRayCastScene.h"

#include <cmath>
#include <limits>

namespace itk
{
namespace RayCastDetail
{
/** One pixel's ray in continuous index space, p(t) = o + t d with t in mm along it, clipped to D
 * (inside the volume, in front of the eye and inside every clip plane) and to R (where opacity can
 * be non-zero: the render region and its one-voxel trilinear apron). Samples sit on a grid
 * anchored at the eye, t_k = k step: segment k is [k step, (k + 1) step]. */
struct RayCastRay
{
  double dir[3]; // physical, unit
  double o[3], d[3];
  double inv[3]; // 1 / d (0 where d is 0): the slab clips and the block exits multiply
  double t0, t1; // D
  double r0, r1; // R, within D

  /** The ray of \a pixel; false when it misses D or R. */
  ITK_COLORVOLUME_ALWAYS_INLINE bool
  SetUp(const RayCastScene & scene, const Index<2> & pixel)
  {
    scene.camera.PixelRay(pixel, dir, o, d);
    for (int k = 0; k < 3; ++k)
    {
      inv[k] = d[k] != 0.0 ? 1.0 / d[k] : 0.0;
    }
    t0 = 0.0;
    t1 = std::numeric_limits<double>::max();
    for (int k = 0; k < 3; ++k)
    {
      if (!ClipSlab(o[k], d[k], inv[k], 0.0, double(scene.camera.volumeHi[k]), t0, t1))
      {
        return false;
      }
    }
    if (!scene.clipPlanes.Clip(o, d, t0, t1) || !(t0 < t1))
    {
      return false;
    }
    r0 = t0;
    r1 = t1;
    for (int k = 0; k < 3; ++k)
    {
      if (!ClipSlab(o[k], d[k], inv[k], double(scene.lo[k] - 1), double(scene.hi[k] + 1), r0, r1))
      {
        return false;
      }
    }
    return true;
  }

  /** Moves the ray's origin along it by \a shift mm (the sample grid with it). */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  Shift(double shift)
  {
    for (int a = 0; a < 3; ++a)
    {
      o[a] += shift * d[a];
    }
    t0 -= shift;
    t1 -= shift;
    r0 -= shift;
    r1 -= shift;
  }
};

/** The segments of a ray that may hold opacity, first to last (within R), and those that lie
 * inside D as a whole (a sample or two to spare for rounding): their samples sit at
 * (k + 1/2) step, the others are clipped to D. */
struct RaySegments
{
  long first, last;
  long wholeFirst, wholeLast;

  RaySegments(const RayCastRay & ray, double step)
    : first(static_cast<long>(std::floor(ray.r0 / step))), last(static_cast<long>(std::floor(ray.r1 / step))),
      wholeFirst(static_cast<long>(std::floor(ray.t0 / step)) + 1),
      wholeLast(static_cast<long>(std::floor(ray.t1 / step)) - 2)
  {}

  bool
  IsWhole(long k) const
  {
    return k >= wholeFirst && k <= wholeLast;
  }
};

/** A ray's composited color and opacity so far (premultiplied). */
struct RayAccumulation
{
  float C[3]{ 0.0f, 0.0f, 0.0f };
  float A{ 0.0f };
};

/** A ray's march between the records' windows (bricks): the next segment to march (the lowest
 * long: from the first), the composited color and opacity so far, whether it is done (left the
 * volume or reached the termination threshold), and where it stopped otherwise: the padded cell
 * of its next sample, outside the window it was marched in. A march resumed in the window that
 * serves that cell continues exactly as if it had not stopped. */
/** What a part march paused inside a part (at a piece after its first) keeps of the pieces before:
 * their length-weighted records and the log2 of their transmittance (PartMarch). */
struct PartPiecesSoFar
{
  float record[8]{};
  double log2Keep{ 0.0 };
};

struct RayMarchState
{
  long next{ std::numeric_limits<long>::min() };
  RayAccumulation acc;
  PartPiecesSoFar piecesSoFar;
  bool done{ false };
  long cell[3]{};
};

/** What every sample of a ray's march shares: compositing (early termination), shading, the
 * opacity correction of whole segments and the padded record grid. */
struct MarchConstants
{
  float threshold;
  bool terminate;
  float half[3]; // the ray's Blinn-Phong halfway vector (0 without specular)
  float colorScale;
  double step, inverseStep, stepOverUnit;
  bool powerOfTwoSteps; // whole segments of 2^stepPower unit distances
  int stepPower;
  bool unitSteps;
  double lo[3];        // the padded records' first index (relative to the largest region)
  double cellLimit[3]; // the padded grid's last cell + 1
  bool prefetch;       // the ray crosses rows or slices (a quarter voxel or more per sample)

  MarchConstants(const RayCastScene & scene, const RayCastRay & ray)
  {
    const RayCastVoxelRecords & records = *scene.records;
    threshold = static_cast<float>(scene.earlyRayTerminationThreshold);
    terminate = scene.earlyRayTerminationThreshold < 1.0;
    scene.lighting.Halfway(ray.dir, half);
    colorScale = records.GetColorScale();
    step = scene.sampling.step;
    inverseStep = 1.0 / step;
    stepOverUnit = step / scene.sampling.unitDistance;
    powerOfTwoSteps = scene.sampling.powerOfTwoSteps;
    stepPower = scene.sampling.stepPower;
    unitSteps = powerOfTwoSteps && stepPower == 0;
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = double(scene.lo[a] - RayCastVoxelRecords::PadLow);
      cellLimit[a] = double(records.GetPadded()[a] - 1);
    }
    // Along x the next records are in the same or the next line.
    prefetch = std::abs(ray.d[1]) * step >= 0.25 || std::abs(ray.d[2]) * step >= 0.25;
  }
};
} // namespace RayCastDetail
} // end namespace itk

#endif
