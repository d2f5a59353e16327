/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastPartMarch_h
#define itkRayCastPartMarch_h

#include "itkRayCastPartSampling.h"
#include "itkColorVolumeFastMath.h"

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
 * axial march, which needs two bilinear records per cell, costs a third to a fourth of it;
 * docs/performance.md).
 *
 * Part P covers [P, P + 1] step / SubSamples of the ray; parts cut by the edge of D are sampled at
 * the middle of what remains, their opacity corrected for its length. With the scene's
 * cellFacePieces a part is also cut where it crosses the faces of cells, and each piece sampled at
 * its middle in its own cell (PartPieces); the part stays one sample, its records its pieces'
 * weighted by their lengths and its transmittance the product of theirs. A piece's records depend
 * on its part P and its place in it alone, so a march paused at a piece whose cell the scene's
 * records do not serve (with what the part's pieces before gave, RayMarchState::piecesSoFar) and
 * resumed in the window that serves it continues exactly (any brick). Empty-space skipping passes over the segments
 * that start and end in an empty block, and over a whole segment whose cells all lie in transparent 2^3-cell groups
 * (their opacity is exactly 0): bit-identical. */

/** Whether the segments of \a ray (of \a step mm) span at most one voxel along every index axis. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
PartMarched(const RayCastRay & ray, double step)
{
  return std::max({ std::abs(ray.d[0]), std::abs(ray.d[1]), std::abs(ray.d[2]) }) * step <= 1.0 + 1e-9;
}

/** Empty-space skipping at segment \a k whose first sample lies in padded cell \a cell: when the
 * cell's block is empty and the segment's last sample (\a lastSample of a step from its start: its
 * last part's middle, or with cell-face pieces its end) lies in it too, \a k becomes the first
 * segment whose last sample may lie beyond the block's exit and the result is true (every sample
 * before lies in the block: opacity exactly 0); in an occupied block \a checkFrom becomes that
 * segment. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
SkipEmptySegmentParts(const RayCastScene & scene,
                      const RayCastRay & ray,
                      const MarchConstants & mc,
                      const long cell[3],
                      double lastSample,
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
  // Segment j's last sample lies at (j + lastSample) step.
  const long next = static_cast<long>(std::floor((exit - margin) * mc.inverseStep - lastSample)) + 1;
  if (!map.IsOccupied(b))
  {
    if (next > k) // (else the segment's last sample may lie beyond the block)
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
 * segment's first and last samples, which hold every sample between: segments span at most one
 * voxel along each axis) lies in a transparent group of the empty-space map, so that each of the
 * segment's samples has opacity exactly 0. False for a cell outside the map. */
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

/** Whether the whole segment of parts [\a k, \a segmentEnd) lies in transparent groups of cells
 * (SegmentCellsTransparent), so that it adds nothing (its samples' records would all be 0): the
 * box of the cells of its first and last samples (the middles of its first and last parts, or
 * with cell-face pieces its start and end), which must be served (a bricked render builds a
 * block's groups with its brick). */
template <bool VPieces>
ITK_COLORVOLUME_ALWAYS_INLINE bool
SegmentInTransparentGroups(const RayCastScene & scene,
                           const MarchConstants & mc,
                           const PartGeometry & g,
                           long k,
                           long segmentEnd)
{
  constexpr double inset = VPieces ? 0.0 : 0.5;
  long first[3], last[3];
  return g.parts.IsWhole(k) && g.parts.IsWhole(segmentEnd - 1) && PartPointCell(mc, g, double(k) + inset, first) &&
         PartPointCell(mc, g, double(segmentEnd) - inset, last) && scene.records->Serves(first) &&
         scene.records->Serves(last) && SegmentCellsTransparent(scene.emptySpace, first, last);
}

/** Where a paused part march resumes: part \a part from its piece \a piece, held in
 * RayMarchState::next as 4 part + piece (the lowest long: from the first part). */
struct PartResume
{
  long part;
  int piece;
};
ITK_COLORVOLUME_ALWAYS_INLINE PartResume
PartResumeOf(long next)
{
  if (next == std::numeric_limits<long>::min())
  {
    return { next, 0 };
  }
  return { next >> 2, static_cast<int>(next & 3) }; // (an arithmetic shift: the floor for parts < 0)
}

/** Fills \a batch with the records of the parts of segment [.., \a segmentEnd) from part \a k (its
 * piece \a piece, with \a state's pieces so far), up to the ray's last part or the first point
 * whose cell the records do not serve (then \a paused is set and \a state says where to resume);
 * returns the part after the batch's last and sets \a any when a part has a corner of opacity.
 * A part sampled once is sampled at its middle; a part cut by the faces of cells (\a VPieces) at
 * the middle of each piece, its records the pieces' weighted by their lengths. */
template <bool VShading, bool VF16C, bool VPieces>
ITK_COLORVOLUME_ALWAYS_INLINE long
FillPartBatch(const RayCastScene & scene,
              const RayCastRay & ray,
              const MarchConstants & mc,
              const PartGeometry & g,
              bool fetchAcross,
              long k,
              int piece,
              long segmentEnd,
              CellCorners<VShading> & corners,
              PartBatch & batch,
              RayMarchState & state,
              bool & paused,
              bool & any)
{
  constexpr float alphaUnit = VShading ? 1.0f / HalfScale : 1.0f;
  const RaySegments & parts = g.parts;
  batch.count = 0;
  batch.pending = 0;
  any = false;
  long next = k;
  const long last = std::min(parts.last, segmentEnd - 1);
  for (; next <= last; ++next, piece = 0)
  {
    PartPlace place;
    if (!PlacePart<VPieces>(scene, ray, mc, g, next, place))
    {
      continue; // (no piece of the ray)
    }
    const bool whole = place.whole;
    float * out = batch.record[batch.count];
    if (place.pieces == 1)
    {
      const PointSample sampled = SamplePartPoint<VShading, VF16C>(
        scene, mc, fetchAcross, place.mid, place.midInside, place.midCell, place.midF, corners, out);
      if (sampled == PointSample::Unserved)
      {
        batch.Flush();
        state.next = 4 * next;
        std::copy(place.midCell, place.midCell + 3, state.cell);
        paused = true;
        return next;
      }
      batch.cut[batch.count] = !whole;
      batch.log2Keep[batch.count] = 0.0;
      if (!whole && out[0] > 0.0f)
      {
        batch.AddPiece(batch.count, out[0], alphaUnit, place.length);
      }
      any = any || sampled == PointSample::Material;
      ++batch.count;
      continue;
    }
    // The pieces, from \a piece (after a pause inside the part, with what the pieces before gave).
    if (!SamplePieces<VShading, VF16C>(scene, mc, fetchAcross, place, next, piece, corners, batch, state, any))
    {
      paused = true;
      return next;
    }
    batch.cut[batch.count] = true;
    ++batch.count;
  }
  batch.Flush();
  return next;
}

/** Composites \a batch's parts front to back into \a acc: their opacity and lit term four lanes
 * at a time, a cut part's opacity 1 - 2^log2Keep. True when the ray reached \a threshold (it is
 * then completed with the color of its last part with material). */
template <bool VShading>
ITK_COLORVOLUME_ALWAYS_INLINE bool
CompositePartBatch(const PartBatch & batch,
                   const SubSampleParts & wholeParts,
                   const RayCastLighting & lighting,
                   const MarchConstants & mc,
                   float threshold,
                   RayAccumulation & acc)
{
  const auto lane = [&](int c, int from) {
    return Float4{
      batch.record[from][c], batch.record[from + 1][c], batch.record[from + 2][c], batch.record[from + 3][c]
    };
  };
  const Float4 none{};
  FourParts half[PartBatch::Capacity / 4];
  for (int h = 0; 4 * h < batch.count; ++h)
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
      // (2^-infinity: FastExp2 clamps to 2^-1022, and a is 1)
      a = static_cast<float>(1.0 - ColorVolumeMath::FastExp2(batch.log2Keep[j]));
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

/** Marches \a ray from \a state as described above, batch by batch of a segment's parts (cut at
 * the faces of cells with \a VPieces); true when it paused at a cell the records do not serve (\a
 * state then says where to resume). */
template <bool VShading, bool VF16C, bool VPieces>
ITK_COLORVOLUME_ALWAYS_INLINE bool
PartMarchOf(const RayCastScene & scene, const RayCastRay & ray, bool fetchAcross, RayMarchState & state)
{
  const MarchConstants mc(scene, ray);
  const RayCastVoxelRecords & records = *scene.records;
  static_assert(SubSamples == 8, "parts of 2^-3 segments");
  constexpr long Parts = SubSamples;
  const double partStep = mc.step / Parts;
  const PartGeometry g{
    RaySegments(ray, partStep),
    partStep,
    mc.stepOverUnit / Parts,
    { HalfExtent(partStep * ray.d[0]), HalfExtent(partStep * ray.d[1]), HalfExtent(partStep * ray.d[2]) },
    { ray.o[0] - mc.lo[0], ray.o[1] - mc.lo[1], ray.o[2] - mc.lo[2] },
    { ray.o[0] + 0.5 * partStep * ray.d[0] - mc.lo[0],
      ray.o[1] + 0.5 * partStep * ray.d[1] - mc.lo[1],
      ray.o[2] + 0.5 * partStep * ray.d[2] - mc.lo[2] },
    { partStep * ray.d[0], partStep * ray.d[1], partStep * ray.d[2] }
  };
  const RaySegments & parts = g.parts;
  const SubSampleParts wholeParts{ mc.powerOfTwoSteps, mc.stepPower - 3, mc.stepOverUnit / SubSamples };
  const RayCastLighting lighting = scene.lighting; // a local copy: its floats stay in registers
  const float threshold = mc.terminate ? mc.threshold : 2.0f;
  RayAccumulation acc = state.acc;
  CellCorners<VShading> corners;
  PartBatch batch;
  const PartResume resume = PartResumeOf(state.next);
  long k = std::max(parts.first, resume.part);
  int piece = k == resume.part ? resume.piece : 0;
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
      // (the segment's first and last samples: its parts' middles, or its start and end)
      constexpr double inset = VPieces ? 0.0 : 0.5;
      if (PartPointCell(mc, g, double(k) + inset, cell) && records.Serves(cell) &&
          SkipEmptySegmentParts(scene, ray, mc, cell, 1.0 - inset / Parts, skipTo, blockCheckFrom))
      {
        k = skipTo * Parts;
        piece = 0;
        continue;
      }
    }
    // Tried only after a segment without opacity (or before the first), so that a ray through
    // tissue does not pay for it.
    if (scene.emptySpaceSkipping && tryGroups && k == segment * Parts &&
        SegmentInTransparentGroups<VPieces>(scene, mc, g, k, segmentEnd))
    {
      k = segmentEnd;
      piece = 0;
      continue;
    }
    // The pieces of the segment's parts from k, up to the ray's last part or the first piece whose
    // cell the records do not serve.
    bool any = false;
    const long next = FillPartBatch<VShading, VF16C, VPieces>(
      scene, ray, mc, g, fetchAcross, k, piece, segmentEnd, corners, batch, state, paused, any);
    k = next;
    piece = 0;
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

/** PartMarchOf, its parts cut at the faces of cells with the scene's cellFacePieces. */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
PartMarch(const RayCastScene & scene, const RayCastRay & ray, bool fetchAcross, RayMarchState & state)
{
  return scene.cellFacePieces ? PartMarchOf<VShading, VF16C, true>(scene, ray, fetchAcross, state)
                              : PartMarchOf<VShading, VF16C, false>(scene, ray, fetchAcross, state);
}
} // namespace RayCastDetail
} // end namespace itk

#endif
