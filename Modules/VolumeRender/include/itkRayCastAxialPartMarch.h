/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastAxialPartMarch_h
#define itkRayCastAxialPartMarch_h

#include "itkRayCastFaceRay.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace itk
{
namespace RayCastDetail
{
/** The axial march: a ray parallel to an index axis (the anatomical views of an unrotated volume,
 * orthographic), its segments spanning at most SubSamples voxels along it, at any sample distance
 * (the default, the smallest spacing, seen along a larger one: 1.25 mm samples across 1.32 mm
 * voxels; with a whole number of segments per voxel, or 2, 4 or 8 voxels per segment, its sample
 * grid is on the voxel planes, AlignToVoxelPlanes, and each part lies in one cell). Each segment's
 * SubSamples parts are sampled at their middles, as the part march samples them, for the cost of
 * two bilinear records per cell: along such a ray the trilinear interpolant is linear inside each
 * cell (between two voxel planes), so each part's records lie between the bilinear records of its
 * cell's two planes (FaceRay, read once per cell), at the fraction of the cell where its middle
 * lies. The parts whose middles lie in one cell are composited four at a time from the cell's
 * start (MakeFourParts and CompositeFourParts, whose records are linear in the lanes' fractions),
 * so a march paused at a cell the records do not serve, and resumed at the cell's first part in
 * the window that serves it, groups them in the same way: any brick gives the same bits. Parts
 * cut by the edge of D are composited alone at the middle of what remains, their opacity corrected
 * for its length. Empty-space skipping passes over the cells of empty blocks, and every march over
 * a cell whose two planes have alpha 0 (alpha >= 0 is linear between them: 0 all along), so that
 * skipping changes no bit. */

/** The bilinear records of a face ray's two most recent voxel planes (FacePlane), by plane. */
struct FacePlaneCache
{
  alignas(32) float records[2][8];
  long plane[2]{ std::numeric_limits<long>::min(), std::numeric_limits<long>::min() };

  /** The records of plane \a p (read unless one of the two held is it). */
  template <bool VShading, bool VF16C>
  ITK_COLORVOLUME_ALWAYS_INLINE const float *
  Get(const FaceRay & face, long p, int keep)
  {
    for (int i = 0; i < 2; ++i)
    {
      if (plane[i] == p)
      {
        return records[i];
      }
    }
    const int slot = 1 - keep; // (never the slot of the other plane in use)
    FacePlane<VShading, VF16C>(face, p, records[slot]);
    plane[slot] = p;
    return records[slot];
  }

  /** The slot that holds plane \a p (0 when neither does). */
  int
  SlotOf(long p) const
  {
    return plane[1] == p ? 1 : 0;
  }
};

/** The parts of an axial march along its face's axis: part P's middle at plane coordinate
 * MiddleOf(P) (padded), the one expression every cell test uses. */
struct AxialParts
{
  double first, step, inverseStep;
  long last; // the ray's last part
  bool forward;

  AxialParts(const FaceRay & face, double partStep, long lastPart)
    : first(face.origin + 0.5 * partStep * face.slope), step(partStep * face.slope),
      inverseStep(1.0 / (partStep * face.slope)), last(lastPart), forward(face.slope > 0.0)
  {}

  double
  MiddleOf(long p) const
  {
    return first + double(p) * step;
  }

  /** The first part from \a from whose middle lies beyond \a plane in the ray's order (at or past
   * it going forward, before it going back): estimated, then settled by MiddleOf itself, so that it
   * is the part the cell tests give whatever the estimate. */
  long
  FirstBeyond(double plane, long from) const
  {
    const auto beyond = [&](long p) { return forward ? MiddleOf(p) >= plane : MiddleOf(p) < plane; };
    long next = std::max(from, static_cast<long>(std::ceil((plane - first) * inverseStep)));
    while (next > from && beyond(next - 1))
    {
      --next;
    }
    while (next <= last && !beyond(next))
    {
      ++next;
    }
    return next;
  }
};

/** From the empty block \a b (index along \a face's axis, in a column of \a count blocks) the last
 * of the run of empty blocks after it in the ray's order whose first cell lies in [\a cellLo,
 * \a cellHi) (a bricked render knows only those blocks). */
ITK_COLORVOLUME_ALWAYS_INLINE long
LastEmptyBlock(const RayCastScene & scene,
               const FaceRay & face,
               const FaceBlocks & blocks,
               long b,
               bool forward,
               long count,
               long cellLo,
               long cellHi)
{
  constexpr long PadLow = RayCastVoxelRecords::PadLow;
  long index[3];
  index[face.minor[0]] = blocks.minor[0];
  index[face.minor[1]] = blocks.minor[1];
  for (;;)
  {
    const long nb = b + (forward ? 1 : -1);
    const long firstCell = PadLow + 8 * nb + (forward ? 0 : 7);
    if (!(nb >= 0 && nb < count && firstCell >= cellLo && firstCell < cellHi))
    {
      return b;
    }
    index[face.axis] = nb;
    if (scene.emptySpace.IsOccupied(index))
    {
      return b;
    }
    b = nb;
  }
}

/** Composites part \a p of \a ray, cut by the edge of D, between its cell's plane records \a s0 and
 * \a s1 (\a u0 the plane coordinate of s0, \a forward the ray's order): alone, at the middle of what
 * remains of it, its opacity corrected for that length. True when the ray reached its threshold. */
template <bool VShading>
ITK_COLORVOLUME_ALWAYS_INLINE bool
CompositeCutPart(const RayCastScene & scene,
                 const RayCastRay & ray,
                 const FaceRay & face,
                 const MarchConstants & mc,
                 const RayCastLighting & lighting,
                 const float * s0,
                 const float * s1,
                 double u0,
                 bool forward,
                 long p,
                 double partStep,
                 RayAccumulation & acc)
{
  const double sA = std::max(double(p) * partStep, ray.t0), sB = std::min(double(p + 1) * partStep, ray.t1);
  if (!(sB > sA))
  {
    return false;
  }
  // (its middle may lie just beyond the cell: the cell's records at its nearer plane)
  const double middle = face.origin + 0.5 * (sA + sB) * face.slope;
  const float u = std::min(std::max(static_cast<float>(forward ? middle - u0 : u0 - middle), 0.0f), 1.0f);
  const SubSampleParts cut{ false, 0, (sB - sA) / scene.sampling.unitDistance };
  const FourParts one =
    MakeFourParts<VShading>(s0, s1, Float4{ u, 0.0f, 0.0f, 0.0f }, Float4{ 1.0f, 0.0f, 0.0f, 0.0f }, cut, lighting);
  return CompositeFourParts(s0, s1, one, mc, acc);
}

/** Marches \a ray (parallel to \a face's axis, parts of at most a voxel along it) from \a state as
 * described above, with \a fetchAcross prefetching what the ray one tile to the right reads; true
 * when it paused at a cell the records do not serve (\a state then holds the cell's first part and
 * the cell), false when the ray is done. */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
AxialPartMarch(const RayCastScene & scene,
               const RayCastRay & ray,
               const MarchConstants & mc,
               const FaceRay & face,
               bool fetchAcross,
               RayMarchState & state)
{
  static_assert(SubSamples == 8, "parts of 2^-3 segments");
  const double partStep = mc.step / SubSamples;
  const RaySegments parts(ray, partStep);
  const AxialParts middles(face, partStep, parts.last);
  const SubSampleParts wholeParts{ mc.powerOfTwoSteps, mc.stepPower - 3, mc.stepOverUnit / SubSamples };
  const RayCastLighting lighting = scene.lighting; // a local copy: its floats stay in registers
  RayAccumulation acc = state.acc;
  const bool forward = middles.forward;
  const int axis = face.axis;
  const long cellLo = scene.records->GetCellLo()[axis], cellHi = scene.records->GetCellHi()[axis];
  const long cells = long(mc.cellLimit[axis]);
  // Empty-space blocks along the column (fixed along the other two axes).
  constexpr long PadLow = RayCastVoxelRecords::PadLow;
  const FaceBlocks blocks(scene, face);
  const long blockCount = blocks.use ? scene.emptySpace.GetCount(axis) : 0;
  long occupiedBlock = std::numeric_limits<long>::min(); // the last block found occupied
  FacePlaneCache planes;
  const bool across = mc.prefetch && fetchAcross && face.across;
  bool paused = false, stopped = false;
  long p = std::max(parts.first, state.next);
  while (p <= parts.last && !stopped)
  {
    const double q = middles.MiddleOf(p);
    if (!(q >= 0.0 && q < double(cells)))
    {
      ++p; // beyond the padded records: no opacity
      continue;
    }
    const long c = static_cast<long>(q);
    if (!face.base || c < cellLo || c >= cellHi)
    {
      PauseAt(face, p, c, state);
      paused = true;
      break;
    }
    // The parts whose middles lie in cell c: [p, end).
    const long end = middles.FirstBeyond(forward ? double(c + 1) : double(c), p + 1);
    const long block = (c - PadLow) >> 3;
    if (blocks.use && c >= PadLow && block < blockCount && block != occupiedBlock)
    {
      long b[3];
      b[axis] = block;
      b[face.minor[0]] = blocks.minor[0];
      b[face.minor[1]] = blocks.minor[1];
      if (!scene.emptySpace.IsOccupied(b))
      {
        // Every cell of the block and of the run of empty blocks after it is transparent: on to
        // the first part beyond them.
        const long last = LastEmptyBlock(scene, face, blocks, block, forward, blockCount, cellLo, cellHi);
        p = middles.FirstBeyond(forward ? double(PadLow + 8 * (last + 1)) : double(PadLow + 8 * last), end);
        continue;
      }
      occupiedBlock = block;
    }
    // The cell's planes in the ray's order: entered at s0, left at s1; a middle at fraction u.
    const long planeIn = forward ? c : c + 1, planeOut = forward ? c + 1 : c;
    const float * s0 = planes.template Get<VShading, VF16C>(face, planeIn, planes.SlotOf(planeOut));
    const int slot0 = planes.SlotOf(planeIn);
    const float * s1 = planes.template Get<VShading, VF16C>(face, planeOut, slot0);
    if (across)
    {
      // (the records the ray one tile to the right reads at this plane: see PrefetchAcross)
      const char * at = face.across + size_t(planeOut - face.planeLo) * face.planeStride;
      __builtin_prefetch(at);
      __builtin_prefetch(at + face.offsets[2]);
    }
    if (!(s0[0] > 0.0f) && !(s1[0] > 0.0f))
    {
      p = end;
      continue; // alpha >= 0 is linear between the planes: 0 all along
    }
    const double u0 = double(planeIn);
    while (p < end && !stopped)
    {
      if (!parts.IsWhole(p))
      {
        stopped = CompositeCutPart<VShading>(scene, ray, face, mc, lighting, s0, s1, u0, forward, p, partStep, acc);
        ++p;
        continue;
      }
      // Up to four whole parts of the cell.
      Float4 u{}, live{};
      for (int n = 0; n < 4 && p < end && parts.IsWhole(p); ++n, ++p)
      {
        const double middle = middles.MiddleOf(p);
        u[n] = static_cast<float>(forward ? middle - u0 : u0 - middle);
        live[n] = 1.0f;
      }
      const FourParts four = MakeFourParts<VShading>(s0, s1, u, live, wholeParts, lighting);
      stopped = CompositeFourParts(s0, s1, four, mc, acc);
    }
  }
  state.acc = acc;
  state.done = !paused;
  return paused;
}
} // namespace RayCastDetail
} // end namespace itk

#endif
