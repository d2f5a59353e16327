/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastPartSampling_h
#define itkRayCastPartSampling_h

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
/** The part march's samples (itkRayCastPartMarch.h): where a part of a segment lies (its middle,
 * and with cell-face pieces where it crosses the faces of cells), the corners of the cell it lies
 * in, its records (the trilinear weighting of those corners, or its pieces' weighted by their
 * lengths) and the batch that holds a segment's parts until they are composited. */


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

} // namespace RayCastDetail
} // end namespace itk

#endif
