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
 * axis-parallel sub-sampled march, which needs one interpolation per segment, costs a third to a
 * fourth of it; docs/performance.md).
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

/** One segment's parts: their records (eight channels with shading; else the first four), and for
 * each whether it is cut (by the faces of cells or by the edge of D: then its records are its
 * pieces' weighted by their lengths and its opacity is 1 - 2^log2Keep, the product of its pieces'
 * transmittances). The log2 of its pieces' transmittances are taken together once the batch is
 * filled (Flush: eight at a time, vectorised), each piece's term added to its part's in order. */
struct PartBatch
{
  static constexpr int Capacity = SubSamples;
  static constexpr int MaxPending = 4 * Capacity; // (up to four pieces a part)
  alignas(32) float record[Capacity][8];
  double log2Keep[Capacity];
  bool cut[Capacity];
  int count;
  // The pieces whose term is pending: 1 - alpha (<= 0 where alpha is 1), length (opacity unit
  // distances), part.
  alignas(64) double pendingKeep[MaxPending];
  double pendingLength[MaxPending];
  int pendingPart[MaxPending];
  int pending;

  /** A piece of part \a part whose records' alpha is \a alphaRecord (> 0, in units of \a
   * alphaUnit), \a length opacity unit distances long (> 0). */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  AddPiece(int part, float alphaRecord, float alphaUnit, double length)
  {
    pendingKeep[pending] = 1.0 - std::min(double(alphaRecord * alphaUnit), 1.0);
    pendingLength[pending] = length;
    pendingPart[pending] = part;
    ++pending;
  }

  /** Adds each pending piece's length times log2(1 - alpha) (FastLog2 in double: every dispatch
   * level the same bits; -infinity where alpha is 1) to its part's log2Keep, in order. */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  Flush()
  {
    for (int from = 0; from < pending; from += 8)
    {
      alignas(64) double logs[8];
      ITK_COLORVOLUME_INDEPENDENT_ITERATIONS
      for (int i = 0; i < 8; ++i)
      {
        const double keep = from + i < pending ? pendingKeep[from + i] : 1.0;
        logs[i] = ColorVolumeMath::FastLog2(keep > 0.0 ? keep : 1.0);
      }
      const int n = std::min(8, pending - from);
      for (int i = 0; i < n; ++i)
      {
        log2Keep[pendingPart[from + i]] +=
          pendingKeep[from + i] > 0.0 ? pendingLength[from + i] * logs[i] : -std::numeric_limits<double>::infinity();
      }
    }
    pending = 0;
  }
};

/** What PartMarch's batches need of a ray: its parts, their length (mm and opacity unit
 * distances), the ray's origin, the middle of part 0 and the step between parts in index space. */
struct PartGeometry
{
  RaySegments parts;
  double partStep;
  double partOverUnit;
  float halfExtent[3]; // half a part's extent along each axis (cells), rounded up
  double origin[3];
  double base[3];
  double partAxis[3];
};

/** Half of \a extent's magnitude (cells) as a float a little above it, so that a part whose
 * middle's fraction of its cell lies within it of the cell's sides is looked at for faces. */
inline float
HalfExtent(double extent)
{
  return static_cast<float>(0.5 * std::abs(extent)) * (1.0f + 0x1p-16f) + 0x1p-20f;
}

/** The fractions \a u[0] = 0 < ... < u[n] = 1 of a part from \a start to \a end (index space)
 * where it crosses the faces of cells (at most one per axis: a part spans less than a voxel along
 * each); returns its number of pieces n, 1 when it lies in one cell. Along a ray the trilinear
 * interpolant has a kink at each face, and near a voxel of opacity 1 the extinction -ln(1 - alpha)
 * changes its slope there by much: a part sampled once across a face misses it (the rings of a
 * perspective view from inside opaque tissue), its pieces sampled each at their middles do not. */
ITK_COLORVOLUME_ALWAYS_INLINE int
PartPieces(const double start[3], const double end[3], double u[5])
{
  int n = 1;
  u[0] = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    const double fs = std::floor(start[a]), fe = std::floor(end[a]);
    if (fs != fe)
    {
      u[n++] = (std::max(fs, fe) - start[a]) / (end[a] - start[a]);
    }
  }
  // (at most three crossings, in order of u)
  if (n > 2 && u[2] < u[1])
  {
    std::swap(u[1], u[2]);
  }
  if (n > 3)
  {
    if (u[3] < u[2])
    {
      std::swap(u[2], u[3]);
    }
    if (u[2] < u[1])
    {
      std::swap(u[1], u[2]);
    }
  }
  u[n] = 1.0;
  return n;
}

/** The padded cell of the point \a at parts along the ray from its origin (a whole part's start,
 * middle or end); false outside the records' cells. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
PartPointCell(const MarchConstants & mc, const PartGeometry & g, double at, long cell[3])
{
  double q[3];
  for (int a = 0; a < 3; ++a)
  {
    q[a] = g.origin[a] + at * g.partAxis[a];
  }
  float f[3];
  return CellOf(mc, q, cell, f);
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

/** What sampling one point of a part found. */
enum class PointSample
{
  Transparent, // outside the records' cells, or in a cell whose corners all have alpha 0: records 0
  Material,
  Unserved // in a cell the records do not serve
};

/** The records at the point \a q (index space) of padded cell \a cell at fractions \a f (\a inside:
 * in the records' cells) into \a out, the corners of its cell loaded into \a corners when the
 * records serve it. */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE PointSample
SamplePartPoint(const RayCastScene & scene,
                const MarchConstants & mc,
                bool fetchAcross,
                const double q[3],
                bool inside,
                const long cell[3],
                const float f[3],
                CellCorners<VShading> & corners,
                float out[8])
{
  const Float8 zero{};
  if (!inside)
  {
    std::memcpy(out, &zero, sizeof(zero));
    return PointSample::Transparent;
  }
  if (cell[0] != corners.cell[0] || cell[1] != corners.cell[1] || cell[2] != corners.cell[2])
  {
    if (!scene.records->Serves(cell))
    {
      return PointSample::Unserved;
    }
    if (mc.prefetch && fetchAcross)
    {
      PrefetchAcross<VShading>(scene, q);
    }
    corners.template Load<VF16C>(*scene.records, cell);
  }
  if (!(corners.maxAlpha > 0.0f))
  {
    std::memcpy(out, &zero, sizeof(zero)); // every corner transparent
    return PointSample::Transparent;
  }
  typename CellCorners<VShading>::Record r;
  corners.At(f, r);
  std::memcpy(out, &r, sizeof(r));
  return PointSample::Material;
}

/** Where part \a next of a ray lies: its middle (index space), its cell and fractions there, its
 * length in opacity unit distances, and (\a VPieces) where it crosses the faces of cells, its
 * start, end and pieces between them (PartPieces; 1 piece otherwise). */
struct PartPlace
{
  bool whole;
  double length;
  double mid[3];
  long midCell[3];
  float midF[3];
  bool midInside;
  int pieces;
  double start[3], end[3], u[5];
};

/** PartPlace of part \a next; false when the ray has no piece of it. */
template <bool VPieces>
ITK_COLORVOLUME_ALWAYS_INLINE bool
PlacePart(const RayCastScene & scene,
          const RayCastRay & ray,
          const MarchConstants & mc,
          const PartGeometry & g,
          long next,
          PartPlace & p)
{
  p.whole = g.parts.IsWhole(next);
  // The part's middle (index space) and length in opacity unit distances; where it crosses the
  // faces of cells also its start and end and its pieces between them.
  p.length = g.partOverUnit;
  p.pieces = 1;
  if (p.whole)
  {
    for (int a = 0; a < 3; ++a)
    {
      p.mid[a] = g.base[a] + double(next) * g.partAxis[a];
    }
  }
  else
  {
    const double s0 = std::max(double(next) * g.partStep, ray.t0);
    const double s1 = std::min(double(next + 1) * g.partStep, ray.t1);
    if (!(s1 > s0))
    {
      return false; // (no piece of the ray)
    }
    p.length = (s1 - s0) / scene.sampling.unitDistance;
    const double t = 0.5 * (s0 + s1);
    for (int a = 0; a < 3; ++a)
    {
      p.mid[a] = ray.o[a] + t * ray.d[a] - mc.lo[a];
      p.start[a] = ray.o[a] + s0 * ray.d[a] - mc.lo[a];
      p.end[a] = ray.o[a] + s1 * ray.d[a] - mc.lo[a];
    }
  }
  p.midInside = CellOf(mc, p.mid, p.midCell, p.midF);
  if constexpr (!VPieces)
  {
    // (one piece: the part's middle)
  }
  else if (p.whole)
  {
    // Whether the part may cross a face (its pieces are found exactly below).
    bool crosses = !p.midInside;
    for (int a = 0; a < 3; ++a)
    {
      crosses = crosses || p.midF[a] < g.halfExtent[a] || p.midF[a] > 1.0f - g.halfExtent[a];
    }
    if (crosses)
    {
      for (int a = 0; a < 3; ++a)
      {
        p.start[a] = g.origin[a] + double(next) * g.partAxis[a];
        p.end[a] = p.start[a] + g.partAxis[a];
      }
      p.pieces = PartPieces(p.start, p.end, p.u);
    }
  }
  else
  {
    p.pieces = PartPieces(p.start, p.end, p.u);
  }
  return true;
}

/** Samples the pieces of the part \a part placed at \a place (more than one) from \a piece (after
 * a pause inside the part, from what \a state's pieces so far gave) into \a batch's next entry:
 * their records weighted by their lengths, their transmittances' log2 pending; false when a piece's
 * cell is not served (\a state then says where to resume, with the pieces before it). */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
SamplePieces(const RayCastScene & scene,
             const MarchConstants & mc,
             bool fetchAcross,
             const PartPlace & place,
             long part,
             int piece,
             CellCorners<VShading> & corners,
             PartBatch & batch,
             RayMarchState & state,
             bool & any)
{
  constexpr float alphaUnit = VShading ? 1.0f / HalfScale : 1.0f;
  constexpr int Channels = VShading ? 8 : 4;
  float sum[8];
  if (piece > 0)
  {
    std::copy(state.piecesSoFar.record, state.piecesSoFar.record + 8, sum);
    batch.log2Keep[batch.count] = state.piecesSoFar.log2Keep;
    any = any || sum[0] > 0.0f;
  }
  else
  {
    std::fill(sum, sum + 8, 0.0f);
    batch.log2Keep[batch.count] = 0.0;
  }
  for (; piece < place.pieces; ++piece)
  {
    const double m = 0.5 * (place.u[piece] + place.u[piece + 1]);
    double q[3];
    for (int a = 0; a < 3; ++a)
    {
      q[a] = place.start[a] + m * (place.end[a] - place.start[a]);
    }
    long cell[3];
    float f[3];
    const bool inside = CellOf(mc, q, cell, f);
    float r[8];
    const PointSample sampled =
      SamplePartPoint<VShading, VF16C>(scene, mc, fetchAcross, q, inside, cell, f, corners, r);
    if (sampled == PointSample::Unserved)
    {
      batch.Flush();
      std::copy(sum, sum + 8, state.piecesSoFar.record);
      state.piecesSoFar.log2Keep = batch.log2Keep[batch.count];
      state.next = 4 * part + piece;
      std::copy(cell, cell + 3, state.cell);
      return false;
    }
    const double fraction = place.u[piece + 1] - place.u[piece];
    if (sampled == PointSample::Material && fraction > 0.0)
    {
      const float w = static_cast<float>(fraction);
      for (int c = 0; c < Channels; ++c)
      {
        sum[c] += w * r[c];
      }
      if (r[0] > 0.0f)
      {
        batch.AddPiece(batch.count, r[0], alphaUnit, place.length * fraction);
      }
      any = true;
    }
  }
  std::memcpy(batch.record[batch.count], sum, sizeof(sum));
  return true;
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
