/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastGeneralMarch_h
#define itkRayCastGeneralMarch_h

#include "itkRayCastRay.h"
#include "itkRayCastShadowMarch.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace itk
{
namespace RayCastDetail
{
/** The ray parameter where \a ray leaves empty-space block \a b. */
ITK_COLORVOLUME_ALWAYS_INLINE double
BlockExit(const RayCastScene & scene, const RayCastRay & ray, const long b[3])
{
  double exit = std::numeric_limits<double>::max();
  for (int a = 0; a < 3; ++a)
  {
    if (ray.d[a] > 0.0)
    {
      exit = std::min(exit, (double(scene.lo[a] + 8 * (b[a] + 1)) - ray.o[a]) * ray.inv[a]);
    }
    else if (ray.d[a] < 0.0)
    {
      exit = std::min(exit, (double(scene.lo[a] + 8 * b[a]) - ray.o[a]) * ray.inv[a]);
    }
  }
  return exit;
}

/** Empty-space skipping in the general march, at sample \a k in padded cell \a cell: when the cell
 * lies in an empty block, \a k becomes the last sample before the block's exit and the result is
 * true (every sample up to the exit has opacity exactly 0); in an occupied block \a checkFrom
 * becomes the first sample that may lie beyond its exit. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
SkipEmptyBlock(const RayCastScene & scene,
               const RayCastRay & ray,
               const MarchConstants & mc,
               const long cell[3],
               long & k,
               long & checkFrom)
{
  const RayCastEmptySpaceMap & map = scene.emptySpace;
  constexpr long PadLow = RayCastVoxelRecords::PadLow;
  const long bx = cell[0] - PadLow, by = cell[1] - PadLow, bz = cell[2] - PadLow;
  if (!(bx >= 0 && by >= 0 && bz >= 0 && (bx >> 3) < map.GetCount(0) && (by >> 3) < map.GetCount(1) &&
        (bz >> 3) < map.GetCount(2)))
  {
    return false;
  }
  // The first sample whose midpoint may lie beyond the block's exit: every sample before it lies
  // in this block (convex, and this sample is inside it).
  const long b[3] = { bx >> 3, by >> 3, bz >> 3 };
  const double exit = BlockExit(scene, ray, b);
  // A margin far above the rounding of the positions: a sample that close to the face is looked
  // at again. (A multiply by 1 / step: its rounding is far below the margin.)
  const double margin = 1e-9 * (std::abs(exit) + mc.step);
  const long next = static_cast<long>(std::floor((exit - margin) * mc.inverseStep - 0.5)) + 1;
  if (!map.IsOccupied(b))
  {
    if (next > k + 1)
    {
      k = next - 1; // the loop's ++k lands on next
    }
    return true;
  }
  checkFrom = next; // occupied: no need to look again before the exit
  return false;
}

/** Prefetches the records of padded position \a q shifted by one tile to the right: a ray across
 * rows or slices needs lines of a new row or slice at every sample, which no hardware prefetcher
 * predicts; the rays of a tile find them in cache (fetched by the tile on their left), and this
 * fetches them for the next one. */
template <bool VShading>
ITK_COLORVOLUME_ALWAYS_INLINE void
PrefetchAcross(const RayCastScene & scene, const double q[3])
{
  const RayCastVoxelRecords & records = *scene.records;
  const long * lo = records.GetCellLo();
  const long * window = records.GetWindow();
  bool ahead = true;
  size_t index[3];
  for (int a = 0; a < 3; ++a)
  {
    const double qa = q[a] + scene.tileAcross[a] - double(lo[a]);
    ahead = ahead && qa >= 0.0 && qa < double(window[a] - 1);
    index[a] = ahead ? static_cast<size_t>(qa) : 0;
  }
  if (ahead)
  {
    const uintptr_t base = VShading ? reinterpret_cast<uintptr_t>(records.GetHalves())
                                    : reinterpret_cast<uintptr_t>(records.GetPremultiplied());
    constexpr size_t RecordBytes = 16; // either record: eight halves or four floats
    const size_t rowBytes = size_t(window[0]) * RecordBytes;
    const size_t sliceBytes = rowBytes * size_t(window[1]);
    const uintptr_t at = base + index[2] * sliceBytes + index[1] * rowBytes + index[0] * RecordBytes;
    __builtin_prefetch(reinterpret_cast<const void *>(at));
    __builtin_prefetch(reinterpret_cast<const void *>(at + rowBytes));
    __builtin_prefetch(reinterpret_cast<const void *>(at + sliceBytes));
    __builtin_prefetch(reinterpret_cast<const void *>(at + sliceBytes + rowBytes));
  }
}

/** The opacity of a segment of \a length (whole: one step) for the sample's \a alpha per unit
 * distance: for whole segments of 2^k unit distances k squarings or square roots, no exp or log. */
ITK_COLORVOLUME_ALWAYS_INLINE float
SegmentOpacity(const MarchConstants & mc, float alpha, bool whole, double length, double unitDistance)
{
  if (whole || length >= mc.step * (1.0 - 1e-12))
  {
    return mc.unitSteps         ? alpha
           : mc.powerOfTwoSteps ? CorrectOpacityPowerOfTwo(alpha, mc.stepPower)
                                : CorrectOpacityFast(alpha, mc.stepOverUnit);
  }
  return CorrectOpacityFast(alpha, length / unitDistance);
}

/** The sample of segment \a k in padded coordinates \a q, and the length of the segment inside D:
 * whole segments' samples sit at base + k stepAxis (one multiply-add per axis), clipped ones at
 * the middle of what remains. False when nothing of the segment lies in D. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
SegmentSample(const RayCastRay & ray,
              const MarchConstants & mc,
              const double base[3],
              const double stepAxis[3],
              long k,
              bool whole,
              double & length,
              double q[3])
{
  length = mc.step;
  if (whole)
  {
    for (int a = 0; a < 3; ++a)
    {
      q[a] = base[a] + double(k) * stepAxis[a];
    }
    return true;
  }
  const double s0 = std::max(double(k) * mc.step, ray.t0);
  const double s1 = std::min(double(k + 1) * mc.step, ray.t1);
  length = s1 - s0;
  if (!(length > 0.0))
  {
    return false;
  }
  const double t = 0.5 * (s0 + s1);
  for (int a = 0; a < 3; ++a)
  {
    q[a] = ray.o[a] + t * ray.d[a] - mc.lo[a];
  }
  return true;
}

/** The records' cell of padded position \a q and the fractions within it; false where every
 * corner lies at least two voxels outside the render region (opacity 0). */
ITK_COLORVOLUME_ALWAYS_INLINE bool
CellOf(const MarchConstants & mc, const double q[3], long cell[3], float f[3])
{
  bool inside = true;
  for (int a = 0; a < 3; ++a)
  {
    inside = inside && q[a] >= 0.0 && q[a] < mc.cellLimit[a];
    cell[a] = inside ? static_cast<long>(q[a]) : 0;
    f[a] = static_cast<float>(q[a] - double(cell[a]));
  }
  return inside;
}

/** Composites a sample of color \a rgb and opacity \a a front to back; true when the ray reached
 * the termination threshold, then completed with this color: the rest of the ray as if the
 * material went on. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
CompositeSample(const MarchConstants & mc, const float rgb[3], float a, RayAccumulation & acc)
{
  const float w = (1.0f - acc.A) * a;
  acc.C[0] += w * rgb[0];
  acc.C[1] += w * rgb[1];
  acc.C[2] += w * rgb[2];
  acc.A += w;
  if (mc.terminate && acc.A >= mc.threshold)
  {
    const float rest = 1.0f - acc.A;
    acc.C[0] += rest * rgb[0];
    acc.C[1] += rest * rgb[1];
    acc.C[2] += rest * rgb[2];
    acc.A = 1.0f;
    return true;
  }
  return false;
}

/** CompositeSample for a float record (alpha, alpha-weighted color) whose segment's opacity \a a
 * is its alpha: w c = (1 - A) alpha (premultiplied / alpha) colorScale, and the division by alpha
 * cancels (it stays only for the color that completes a stopped ray). */
ITK_COLORVOLUME_ALWAYS_INLINE bool
CompositePremultipliedSample(const MarchConstants & mc, const float sample[4], float a, RayAccumulation & acc)
{
  const float w = (1.0f - acc.A) * mc.colorScale;
  acc.C[0] += w * sample[1];
  acc.C[1] += w * sample[2];
  acc.C[2] += w * sample[3];
  acc.A += (1.0f - acc.A) * a;
  if (mc.terminate && acc.A >= mc.threshold)
  {
    const float rest = (1.0f - acc.A) * (mc.colorScale / sample[0]);
    acc.C[0] += rest * sample[1];
    acc.C[1] += rest * sample[2];
    acc.C[2] += rest * sample[3];
    acc.A = 1.0f;
    return true;
  }
  return false;
}

/** The general march: one sample at the middle of each segment (clipped segments at the middle
 * of what remains), color and opacity interpolated trilinearly, opacity corrected for the
 * segment's length, lit (VShading: RayCastLighting, with shadow rays where the scene has them) and
 * composited front to back; a ray that reaches the termination threshold is completed with its
 * last sample's color, C += (1 - A) c, A = 1 (what the ray gives if the material goes on).
 * It marches from \a state (premultiplied RGBA before the background so far) and stops at the
 * first sample whose cell the scene's records do not serve (true, \a state says where), or at
 * the end of the ray (false, \a state done). */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
GeneralMarch(const RayCastScene & scene, const RayCastRay & ray, bool fetchAcross, RayMarchState & state)
{
  const MarchConstants mc(scene, ray);
  const RaySegments segments(ray, mc.step);
  const RayCastVoxelRecords & records = *scene.records;
  // Of the records' alpha: half floats times HalfScale with shading, float without.
  constexpr float alphaUnit = VShading ? 1.0f / HalfScale : 1.0f;
  const double base[3] = { ray.o[0] + 0.5 * mc.step * ray.d[0] - mc.lo[0],
                           ray.o[1] + 0.5 * mc.step * ray.d[1] - mc.lo[1],
                           ray.o[2] + 0.5 * mc.step * ray.d[2] - mc.lo[2] };
  const double stepAxis[3] = { mc.step * ray.d[0], mc.step * ray.d[1], mc.step * ray.d[2] };
  RayAccumulation acc = state.acc;
  const long from = std::max(segments.first, state.next);
  long blockCheckFrom = from; // samples before it lie in an occupied block already looked up
  bool paused = false;
  for (long k = from; k <= segments.last; ++k)
  {
    const bool whole = segments.IsWhole(k);
    double length;
    double q[3];
    long cell[3];
    float f[3];
    if (!SegmentSample(ray, mc, base, stepAxis, k, whole, length, q) || !CellOf(mc, q, cell, f))
    {
      continue;
    }
    if (!records.Serves(cell))
    {
      state.next = k;
      std::copy(cell, cell + 3, state.cell);
      paused = true;
      break;
    }
    if (scene.emptySpaceSkipping && k >= blockCheckFrom && SkipEmptyBlock(scene, ray, mc, cell, k, blockCheckFrom))
    {
      continue;
    }
    if (mc.prefetch && fetchAcross)
    {
      PrefetchAcross<VShading>(scene, q);
    }
    alignas(32) float sample[8];
    bool opaque;
    if constexpr (VShading)
    {
      opaque = records.InterpolateCell<8, VF16C>(cell, f, sample);
    }
    else
    {
      opaque = records.InterpolateCell<4>(cell, f, sample);
    }
    if (!opaque)
    {
      continue;
    }
    const float alpha = std::min(sample[0] * alphaUnit, 1.0f);
    const float a = SegmentOpacity(mc, alpha, whole, length, scene.sampling.unitDistance);
    if constexpr (!VShading)
    {
      if (mc.unitSteps && alpha == sample[0] && (whole || length >= mc.step * (1.0 - 1e-12)))
      {
        if (CompositePremultipliedSample(mc, sample, a, acc))
        {
          break;
        }
        continue;
      }
    }
    const float toColor = mc.colorScale / sample[0]; // alpha-weighted color (both in record units) to color
    float rgb[3] = { sample[1] * toColor, sample[2] * toColor, sample[3] * toColor };
    if constexpr (VShading)
    {
      float shadow = 1.0f;
      if (scene.lighting.shadows)
      {
        double p[3];
        for (int c = 0; c < 3; ++c)
        {
          p[c] = q[c] + mc.lo[c]; // the sample's continuous index
        }
        shadow = static_cast<float>(ShadowTransmittance(scene, p));
      }
      const float n[3] = { sample[4], sample[5], sample[6] };
      scene.lighting.Shade(n, mc.half, shadow, rgb);
    }
    if (CompositeSample(mc, rgb, a, acc))
    {
      break;
    }
  }
  state.acc = acc;
  state.done = !paused;
  return paused;
}
} // namespace RayCastDetail
} // end namespace itk

#endif
