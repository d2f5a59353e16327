/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastPartMarch_h
#define itkRayCastPartMarch_h

#include "itkRayCastGeneralMarch.h"
#include "itkRayCastSubSampleCompositing.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace itk
{
namespace RayCastDetail
{
/** The part march: rays in any direction (oblique, perspective, from inside the volume) without
 * shadows or specular light, whose segments span at most one voxel along every index axis (one
 * sample per voxel or more). Along such a ray the trilinear interpolant is piecewise cubic, with
 * kinks wherever the ray crosses a cell's side, so the records at a segment's ends (or its middle)
 * do not give them anywhere between. Each segment is marched as its SubSamples parts instead, each
 * sampled exactly at its middle: the records of the cell a part lies in are read once (eight
 * corners, converted once) while the ray stays in the cell, and each part's records are their
 * trilinear weighting (eight multiply-adds of eight channels); the parts' opacity (corrected for
 * an eighth of a segment: square roots, no exp or log) and lit term are computed four lanes at a
 * time, and the parts are composited front to back one by one. So a ray in any direction gets
 * SubSamples times the samples for 2.5 to 4 times the cost of one sample per segment (the
 * axis-parallel sub-sampled march, which needs one interpolation per segment, costs a third to a
 * fourth of it; docs/performance.md).
 *
 * Part P covers [P, P + 1] step / SubSamples of the ray; parts cut by the edge of D are sampled at
 * the middle of what remains, their opacity corrected for its length. A part's records depend on
 * P alone, and compositing is one part at a time, so a march paused at a part whose cell the
 * scene's records do not serve and resumed in the window that serves it continues exactly (any
 * brick). Empty-space skipping passes over the parts whose middles lie in an empty block, and
 * over a whole segment whose cells all lie in transparent 2^3-cell groups (their opacity is exactly
 * 0): bit-identical. */

/** Whether the segments of \a ray (of \a step mm) span at most one voxel along every index axis. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
PartMarched(const RayCastRay & ray, double step)
{
  return std::max({ std::abs(ray.d[0]), std::abs(ray.d[1]), std::abs(ray.d[2]) }) * step <= 1.0 + 1e-9;
}

/** The eight corner records of one cell, as floats (with shading the two alpha halves added). */
template <bool VShading>
struct CellCorners
{
  using Record = std::conditional_t<VShading, Float8, Float4>;
  Record corner[8];
  float maxAlpha;
  long cell[3]{ std::numeric_limits<long>::min(), 0, 0 };

  template <bool VF16C>
  ITK_COLORVOLUME_ALWAYS_INLINE void
  Load(const RayCastVoxelRecords & records, const long at[3])
  {
    const size_t R = records.GetRecordSize();
    const long * window = records.GetWindow();
    const size_t sy = size_t(window[0]) * R, sz = size_t(window[0]) * size_t(window[1]) * R;
    const size_t offsets[8] = { 0, R, sy, sy + R, sz, sz + R, sz + sy, sz + sy + R };
    const size_t first = records.Offset(at);
    for (int c = 0; c < 8; ++c)
    {
      if constexpr (VShading)
      {
        Float8 v;
        HalvesToFloats<VF16C>(records.GetHalves() + first + offsets[c], v);
        v[0] += v[7];
        corner[c] = v;
      }
      else
      {
        std::memcpy(&corner[c], records.GetPremultiplied() + first + offsets[c], sizeof(Float4));
      }
    }
    maxAlpha = std::max(std::max(std::max(corner[0][0], corner[1][0]), std::max(corner[2][0], corner[3][0])),
                        std::max(std::max(corner[4][0], corner[5][0]), std::max(corner[6][0], corner[7][0])));
    std::copy(at, at + 3, cell);
  }

  /** The records at fractions \a f of the cell: alpha, the alpha-weighted color and (with
   * shading) the normal, from weights >= 0 (so alpha is exactly 0 where every corner's is). */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  At(const float f[3], Record & r) const
  {
    const float gx = 1.0f - f[0], gy = 1.0f - f[1], gz = 1.0f - f[2];
    const float wyz[4] = { gy * gz, f[1] * gz, gy * f[2], f[1] * f[2] };
    const Record row0 = gx * corner[0] + f[0] * corner[1];
    const Record row1 = gx * corner[2] + f[0] * corner[3];
    const Record row2 = gx * corner[4] + f[0] * corner[5];
    const Record row3 = gx * corner[6] + f[0] * corner[7];
    r = (wyz[0] * row0 + wyz[1] * row1) + (wyz[2] * row2 + wyz[3] * row3);
  }
};

/** Empty-space skipping at segment \a k whose first part's middle lies in padded cell \a cell:
 * when the cell's block is empty and the segment's last part's middle lies in it too, \a k becomes
 * the first segment whose last part's middle may lie beyond the block's exit and the result is
 * true (every part before has opacity exactly 0); in an occupied block \a checkFrom becomes that
 * segment. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
SkipEmptySegmentParts(const RayCastScene & scene,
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
  const long b[3] = { bx >> 3, by >> 3, bz >> 3 };
  const double exit = BlockExit(scene, ray, b);
  const double margin = 1e-9 * (std::abs(exit) + mc.step);
  // Segment j's last part's middle lies at (j + 1 - 1 / (2 SubSamples)) step.
  const long next = static_cast<long>(std::floor((exit - margin) * mc.inverseStep - (1.0 - 0.5 / SubSamples))) + 1;
  if (!map.IsOccupied(b))
  {
    if (next > k) // (else the segment's last part may lie beyond the block)
    {
      k = next;
      return true;
    }
    return false;
  }
  checkFrom = next;
  return false;
}

/** Whether every cell of the box of padded cells between \a a and \a b (the cells of a whole
 * segment's first and last parts, which hold every part between: segments span at most one voxel
 * along each axis) lies in a transparent group of the empty-space map, so that each of the
 * segment's parts has opacity exactly 0. False for a cell outside the map. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
SegmentCellsTransparent(const RayCastEmptySpaceMap & map, const long a[3], const long b[3])
{
  constexpr long PadLow = RayCastVoxelRecords::PadLow;
  long lo[3], hi[3];
  for (int axis = 0; axis < 3; ++axis)
  {
    const long l = std::min(a[axis], b[axis]) - PadLow, h = std::max(a[axis], b[axis]) - PadLow;
    if (!(l >= 0 && h < map.GetSize(axis)))
    {
      return false;
    }
    lo[axis] = l >> 1;
    hi[axis] = h >> 1;
  }
  for (long gz = lo[2]; gz <= hi[2]; ++gz)
  {
    for (long gy = lo[1]; gy <= hi[1]; ++gy)
    {
      for (long gx = lo[0]; gx <= hi[0]; ++gx)
      {
        if (map.IsGroupOccupied(gx, gy, gz))
        {
          return false;
        }
      }
    }
  }
  return true;
}

/** Up to eight consecutive parts of a ray: their records (eight channels with shading; else the
 * first four), and for each whether it was cut by the edge of D (then its length in opacity unit
 * distances). */
struct PartBatch
{
  alignas(32) float record[8][8];
  double cutLength[8];
  bool cut[8];
  int count;
};

/** What PartMarch's batches need of a ray: its parts, their length and the middle of part 0 and
 * the step between parts' middles in index space. */
struct PartGeometry
{
  RaySegments parts;
  double partStep;
  double base[3];
  double partAxis[3];
};

/** The padded cell of whole part \a k's middle; false outside the records' cells. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
WholePartCell(const MarchConstants & mc, const PartGeometry & g, long k, long cell[3])
{
  double q[3];
  for (int a = 0; a < 3; ++a)
  {
    q[a] = g.base[a] + double(k) * g.partAxis[a];
  }
  float f[3];
  return CellOf(mc, q, cell, f);
}

/** Whether the whole segment of parts [\a k, \a segmentEnd) lies in transparent groups of cells
 * (SegmentCellsTransparent), so that it adds nothing (its parts' records would all be 0). Its
 * first and last parts' cells must be served: a bricked render builds a block's groups with its
 * brick. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
SegmentInTransparentGroups(const RayCastScene & scene,
                           const MarchConstants & mc,
                           const PartGeometry & g,
                           long k,
                           long segmentEnd)
{
  long first[3], last[3];
  return g.parts.IsWhole(k) && g.parts.IsWhole(segmentEnd - 1) && WholePartCell(mc, g, k, first) &&
         WholePartCell(mc, g, segmentEnd - 1, last) && scene.records->Serves(first) && scene.records->Serves(last) &&
         SegmentCellsTransparent(scene.emptySpace, first, last);
}

/** Fills \a batch with the records of the parts of segment [.., \a segmentEnd) from \a k, up to
 * the ray's last part or the first whose cell the records do not serve (then \a paused is set
 * and \a state says where to resume); returns the part after the batch's last and sets \a any
 * when a part has a corner of opacity. */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE long
FillPartBatch(const RayCastScene & scene,
              const RayCastRay & ray,
              const MarchConstants & mc,
              const PartGeometry & g,
              bool fetchAcross,
              long k,
              long segmentEnd,
              CellCorners<VShading> & corners,
              PartBatch & batch,
              RayMarchState & state,
              bool & paused,
              bool & any)
{
  const RaySegments & parts = g.parts;
  const double partStep = g.partStep;
  const RayCastVoxelRecords & records = *scene.records;
  const Float8 zero{};
  batch.count = 0;
  any = false;
  long next = k;
  const long last = std::min(parts.last, segmentEnd - 1);
  for (; next <= last; ++next)
  {
    const bool whole = parts.IsWhole(next);
    double q[3];
    float * out = batch.record[batch.count];
    batch.cut[batch.count] = !whole;
    if (whole)
    {
      for (int a = 0; a < 3; ++a)
      {
        q[a] = g.base[a] + double(next) * g.partAxis[a];
      }
    }
    else
    {
      const double s0 = std::max(double(next) * partStep, ray.t0);
      const double s1 = std::min(double(next + 1) * partStep, ray.t1);
      if (!(s1 > s0))
      {
        std::memcpy(out, &zero, sizeof(zero));
        batch.cutLength[batch.count++] = 0.0;
        continue;
      }
      batch.cutLength[batch.count] = (s1 - s0) / scene.sampling.unitDistance;
      const double t = 0.5 * (s0 + s1);
      for (int a = 0; a < 3; ++a)
      {
        q[a] = ray.o[a] + t * ray.d[a] - mc.lo[a];
      }
    }
    long cell[3];
    float f[3];
    if (!CellOf(mc, q, cell, f))
    {
      std::memcpy(out, &zero, sizeof(zero));
      ++batch.count;
      continue;
    }
    if (cell[0] != corners.cell[0] || cell[1] != corners.cell[1] || cell[2] != corners.cell[2])
    {
      if (!records.Serves(cell))
      {
        state.next = next;
        std::copy(cell, cell + 3, state.cell);
        paused = true;
        break;
      }
      if (mc.prefetch && fetchAcross)
      {
        PrefetchAcross<VShading>(scene, q);
      }
      corners.template Load<VF16C>(records, cell);
    }
    if (!(corners.maxAlpha > 0.0f))
    {
      std::memcpy(out, &zero, sizeof(zero)); // every corner transparent
      ++batch.count;
      continue;
    }
    typename CellCorners<VShading>::Record r;
    corners.At(f, r);
    std::memcpy(out, &r, sizeof(r));
    any = true;
    ++batch.count;
  }
  return next;
}

/** Composites \a batch's parts front to back into \a acc: their opacity and lit term four lanes at
 * a time, a part cut by the edge of D with its own length. True when the ray reached \a threshold
 * (it is then completed with the color of its last part with material). */
template <bool VShading>
ITK_COLORVOLUME_ALWAYS_INLINE bool
CompositePartBatch(const PartBatch & batch,
                   const SubSampleParts & wholeParts,
                   const RayCastLighting & lighting,
                   const MarchConstants & mc,
                   float threshold,
                   RayAccumulation & acc)
{
  constexpr float alphaUnit = VShading ? 1.0f / HalfScale : 1.0f;
  const auto lane = [&](int c, int from) {
    return Float4{
      batch.record[from][c], batch.record[from + 1][c], batch.record[from + 2][c], batch.record[from + 3][c]
    };
  };
  const Float4 none{};
  FourParts half[2];
  for (int h = 0; h < 2 && 4 * h < batch.count; ++h)
  {
    if constexpr (VShading)
    {
      half[h] = MakeFourPartsOf<VShading>(
        none, lane(0, 4 * h), lane(4, 4 * h), lane(5, 4 * h), lane(6, 4 * h), wholeParts, lighting);
    }
    else
    {
      half[h] = MakeFourPartsOf<VShading>(none, lane(0, 4 * h), none, none, none, wholeParts, lighting);
    }
  }
  for (int j = 0; j < batch.count; ++j)
  {
    const float * r = batch.record[j];
    const float alphaRecord = r[0];
    if (!(alphaRecord > 0.0f))
    {
      continue;
    }
    float a = half[j >> 2].a[j & 3];
    float ratio = half[j >> 2].ratio[j & 3];
    if (batch.cut[j])
    {
      a = static_cast<float>(CorrectOpacity(double(std::min(alphaRecord * alphaUnit, 1.0f)), batch.cutLength[j]));
      ratio = a / alphaRecord;
    }
    const float lit = half[j >> 2].lit[j & 3];
    const float w = (1.0f - acc.A) * (mc.colorScale * ratio * lit);
    acc.C[0] += w * r[1];
    acc.C[1] += w * r[2];
    acc.C[2] += w * r[3];
    acc.A = a + acc.A * (1.0f - a);
    if (acc.A >= threshold)
    {
      const float rest = (1.0f - acc.A) * mc.colorScale * lit / alphaRecord;
      acc.C[0] += rest * r[1];
      acc.C[1] += rest * r[2];
      acc.C[2] += rest * r[3];
      acc.A = 1.0f;
      return true;
    }
  }
  return false;
}

/** Marches \a ray from \a state as described above, batch by batch of a segment's parts; true when
 * it paused at a cell the records do not serve (\a state then says where to resume). */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
PartMarch(const RayCastScene & scene, const RayCastRay & ray, bool fetchAcross, RayMarchState & state)
{
  const MarchConstants mc(scene, ray);
  const RayCastVoxelRecords & records = *scene.records;
  static_assert(SubSamples == 8, "parts of 2^-3 segments");
  constexpr long Parts = SubSamples;
  const double partStep = mc.step / Parts;
  const PartGeometry g{ RaySegments(ray, partStep),
                        partStep,
                        { ray.o[0] + 0.5 * partStep * ray.d[0] - mc.lo[0],
                          ray.o[1] + 0.5 * partStep * ray.d[1] - mc.lo[1],
                          ray.o[2] + 0.5 * partStep * ray.d[2] - mc.lo[2] },
                        { partStep * ray.d[0], partStep * ray.d[1], partStep * ray.d[2] } };
  const RaySegments & parts = g.parts;
  const SubSampleParts wholeParts{ mc.powerOfTwoSteps, mc.stepPower - 3, mc.stepOverUnit / SubSamples };
  const RayCastLighting lighting = scene.lighting; // a local copy: its floats stay in registers
  const float threshold = mc.terminate ? mc.threshold : 2.0f;
  RayAccumulation acc = state.acc;
  CellCorners<VShading> corners;
  PartBatch batch;
  long k = std::max(parts.first, state.next);
  long blockCheckFrom = std::numeric_limits<long>::min(); // segments before it start in an occupied block
  bool paused = false;
  bool stopped = false;
  bool tryGroups = true; // whether the last segment marched had no opacity
  while (k <= parts.last && !paused && !stopped)
  {
    const long segment = k >= 0 ? k / Parts : -((Parts - 1 - k) / Parts);
    const long segmentEnd = (segment + 1) * Parts; // its parts are [segment Parts, segmentEnd)
    if (scene.emptySpaceSkipping && k == segment * Parts && segment >= blockCheckFrom && parts.IsWhole(k))
    {
      long cell[3];
      long skipTo = segment;
      // (a bricked render builds a block's map with its brick: only a served cell's block is known)
      if (WholePartCell(mc, g, k, cell) && records.Serves(cell) &&
          SkipEmptySegmentParts(scene, ray, mc, cell, skipTo, blockCheckFrom))
      {
        k = skipTo * Parts;
        continue;
      }
    }
    // Tried only after a segment without opacity (or before the first), so that a ray through
    // tissue does not pay for it.
    if (scene.emptySpaceSkipping && tryGroups && k == segment * Parts &&
        SegmentInTransparentGroups(scene, mc, g, k, segmentEnd))
    {
      k = segmentEnd;
      continue;
    }
    // The segment's parts from k, up to the ray's last or the first whose cell the records do not
    // serve.
    bool any = false;
    const long next =
      FillPartBatch<VShading, VF16C>(scene, ray, mc, g, fetchAcross, k, segmentEnd, corners, batch, state, paused, any);
    k = next;
    tryGroups = !any;
    if (!any)
    {
      continue;
    }
    stopped = CompositePartBatch<VShading>(batch, wholeParts, lighting, mc, threshold, acc);
  }
  state.acc = acc;
  state.done = !paused;
  return paused;
}
} // namespace RayCastDetail
} // end namespace itk

#endif
