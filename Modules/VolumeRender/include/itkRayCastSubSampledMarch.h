/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastSubSampledMarch_h
#define itkRayCastSubSampledMarch_h

#include "itkRayCastRay.h"
#include "itkRayCastSubSampleCompositing.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

namespace itk
{
namespace RayCastDetail
{
/** The axis-parallel sub-sampled march. Color, opacity and (with shading) the lit term change
 * from voxel to voxel in textured tissue, and emission-absorption is not linear in them, which
 * one sample per segment at its middle does not resolve. Without shadows or specular light, a ray
 * parallel to an index axis (within 1e-9) with a whole number of segments per voxel along it, or
 * 2, 4 or 8 voxels per segment, has its sample grid moved by less than a step so that the
 * segments' ends lie on voxel planes (AlignToVoxelPlanes): each segment (or each cell of a longer
 * one, which holds 4, 2 or 1 of its parts) then lies in one cell, where the trilinear interpolant is
 * linear along the ray, so the records at its two ends (the end of one segment is the start of
 * the next) give them anywhere between exactly. Each segment is composited as SubSamples samples
 * at the middles of its parts (CompositeSubSamples, two sets of four lanes): the result of
 * SubSamples times the samples for the cost of one interpolation per segment. A voxel plane's
 * records are the bilinear interpolation of four records, whose weights are fixed for the ray
 * (FaceRay); either kind of record (eight halves with shading, four floats without) is 16 bytes.
 * Segments clipped by the volume or a clip plane are sub-sampled between their clipped ends. The
 * compositing of the parts is in itkRayCastSubSampleCompositing.h. */
/** Bytes per voxel record, of either kind. */
constexpr size_t RecordBytes = 16;

/** A ray parallel to index axis \a axis: its cell and fractions along the other two axes are
 * fixed, hence the four records of each voxel plane it crosses (\a base + plane * planeStride +
 * offsets) and their bilinear weights. The plane coordinate at ray parameter t is
 * origin + t slope (padded coordinates, below \a planes). */
struct FaceRay
{
  // No default member initialisers: MakeFaceRay sets what each use reads (a face ray is made for
  // every aligned ray, and zeroing all of it compiles to 512-bit stores on the AVX-512 level).
  bool column;       // the ray's column lies in the padded grid
  const char * base; // plane planeLo's records of the column in the records' window, or null
  long planeLo;
  size_t planeStride; // bytes
  size_t offsets[4];  // bytes
  float weights[4];
  double origin;
  double slope;
  double planes;
  int axis;
  int minor[2];        // the other two axes
  long cell[2];        // the ray's cell along them
  const char * across; // base of the ray one tile to the right (prefetch), or null
};

/** Whether \a ray runs parallel to an index axis (within 1e-9 of its direction), \a axis then that
 * axis. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
AxisParallel(const RayCastRay & ray, int & axis)
{
  axis = 0;
  for (int a = 1; a < 3; ++a)
  {
    axis = std::abs(ray.d[a]) > std::abs(ray.d[axis]) ? a : axis;
  }
  const double along = std::abs(ray.d[axis]);
  bool parallel = along > 0.0;
  for (int a = 0; a < 3; ++a)
  {
    parallel = parallel && (a == axis || std::abs(ray.d[a]) <= 1e-9 * along);
  }
  return parallel;
}

/** Whether \a ray (without shadows or specular light) is parallel to an index axis with a
 * whole number of segments per voxel along it, or of 2, 4 or 8 voxels per segment; then its origin
 * is moved along it onto a voxel plane of that axis, \a sliceAxis is the axis, \a
 * segmentsPerVoxel and \a voxelsPerSegment the numbers (one of them 1). */
ITK_COLORVOLUME_ALWAYS_INLINE bool
AlignToVoxelPlanes(RayCastRay & ray, double step, int & sliceAxis, long & segmentsPerVoxel, long & voxelsPerSegment)
{
  int & major = sliceAxis;
  const bool axial = AxisParallel(ray, major);
  const double along = std::abs(ray.d[major]);
  const double perVoxel = 1.0 / (along * step); // segments per voxel along the ray
  const double whole = std::round(perVoxel);
  const double perSegment = along * step; // voxels per segment
  const double voxels = std::round(perSegment);
  if (axial && whole >= 1.0 && std::abs(perVoxel - whole) <= 1e-9 * perVoxel)
  {
    segmentsPerVoxel = static_cast<long>(whole);
    voxelsPerSegment = 1;
  }
  else if (axial && (voxels == 2.0 || voxels == 4.0 || voxels == 8.0) &&
           std::abs(perSegment - voxels) <= 1e-9 * perSegment)
  {
    segmentsPerVoxel = 1;
    voxelsPerSegment = static_cast<long>(voxels);
  }
  else
  {
    return false;
  }
  ray.Shift((std::round(ray.o[major]) - ray.o[major]) / ray.d[major]);
  return true;
}

/** The FaceRay of an aligned ray along \a sliceAxis; column is false where the ray's column lies
 * outside the padded records (then no sample of it is inside them), base null where it lies
 * outside the records' window. */
ITK_COLORVOLUME_ALWAYS_INLINE FaceRay
MakeFaceRay(const RayCastScene & scene, const RayCastRay & ray, const MarchConstants & mc, int sliceAxis)
{
  const RayCastVoxelRecords & records = *scene.records;
  FaceRay face;
  face.column = false;
  face.base = nullptr;
  face.across = nullptr;
  face.axis = sliceAxis;
  face.origin = ray.o[sliceAxis] - mc.lo[sliceAxis];
  face.slope = ray.d[sliceAxis];
  face.planes = mc.cellLimit[sliceAxis];
  const long * window = records.GetWindow();
  const long * lo = records.GetCellLo();
  const long * hi = records.GetCellHi();
  const size_t stride[3] = { RecordBytes,
                             size_t(window[0]) * RecordBytes,
                             size_t(window[0]) * size_t(window[1]) * RecordBytes };
  const int a1 = sliceAxis == 0 ? 1 : 0, a2 = sliceAxis == 2 ? 1 : 2;
  const double middle = 0.5 * (std::max(ray.r0, ray.t0) + std::min(ray.r1, ray.t1));
  const double q1 = ray.o[a1] + middle * ray.d[a1] - mc.lo[a1], q2 = ray.o[a2] + middle * ray.d[a2] - mc.lo[a2];
  if (!(q1 >= 0.0 && q1 < mc.cellLimit[a1] && q2 >= 0.0 && q2 < mc.cellLimit[a2]))
  {
    return face;
  }
  const long c1 = static_cast<long>(q1), c2 = static_cast<long>(q2);
  const float f1 = static_cast<float>(q1 - double(c1)), f2 = static_cast<float>(q2 - double(c2));
  const float g1 = 1.0f - f1, g2 = 1.0f - f2;
  face.weights[0] = g1 * g2;
  face.weights[1] = f1 * g2;
  face.weights[2] = g1 * f2;
  face.weights[3] = f1 * f2;
  face.offsets[0] = 0;
  face.offsets[1] = stride[a1];
  face.offsets[2] = stride[a2];
  face.offsets[3] = stride[a1] + stride[a2];
  face.planeStride = stride[sliceAxis];
  face.planeLo = lo[sliceAxis];
  face.column = true;
  face.minor[0] = a1;
  face.minor[1] = a2;
  face.cell[0] = c1;
  face.cell[1] = c2;
  if (!(c1 >= lo[a1] && c1 < hi[a1] && c2 >= lo[a2] && c2 < hi[a2]))
  {
    return face;
  }
  const char * records0 = records.GetRecordSize() == 8 ? reinterpret_cast<const char *>(records.GetHalves())
                                                       : reinterpret_cast<const char *>(records.GetPremultiplied());
  face.base = records0 + size_t(c1 - lo[a1]) * stride[a1] + size_t(c2 - lo[a2]) * stride[a2];
  const double n1 = q1 + scene.tileAcross[a1] - double(lo[a1]), n2 = q2 + scene.tileAcross[a2] - double(lo[a2]);
  if (n1 >= 0.0 && n1 < double(window[a1] - 1) && n2 >= 0.0 && n2 < double(window[a2] - 1))
  {
    face.across = records0 + size_t(n1) * stride[a1] + size_t(n2) * stride[a2];
  }
  return face;
}

/** The records of \a face's ray on voxel plane \a plane: the plane's four records weighted (with
 * shading eight channels, the last folded into alpha; without, four, the rest 0). */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
FacePlane(const FaceRay & face, long plane, float out[8])
{
  const char * p = face.base + size_t(plane - face.planeLo) * face.planeStride;
  if constexpr (VShading)
  {
    Float8 acc = { 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f };
    for (int c = 0; c < 4; ++c)
    {
      Float8 v;
      HalvesToFloats<VF16C>(reinterpret_cast<const uint16_t *>(p + face.offsets[c]), v);
      acc += face.weights[c] * v;
    }
    acc[0] += acc[7];
    std::memcpy(out, &acc, sizeof(acc));
  }
  else
  {
    Float4 acc = { 0.0f, 0.0f, 0.0f, 0.0f };
    for (int c = 0; c < 4; ++c)
    {
      Float4 v;
      std::memcpy(&v, p + face.offsets[c], sizeof(v));
      acc += face.weights[c] * v;
    }
    std::memcpy(out, &acc, sizeof(acc));
    std::fill(out + 4, out + 8, 0.0f);
  }
}

/** The records at ray parameter \a t of the ray o + t d (padded coordinates o - lo), or their
 * bilinear interpolation in the voxel plane of \a axis where the point lies on one (to 1e-6
 * voxel); 0 beyond the padded records. Channels as FacePlane's. */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
SampleAt(const RayCastVoxelRecords & records,
         const RayCastRay & ray,
         const MarchConstants & mc,
         int axis,
         double t,
         float out[8])
{
  long cell[3];
  float f[3];
  for (int a = 0; a < 3; ++a)
  {
    const double q = ray.o[a] + t * ray.d[a] - mc.lo[a];
    if (!(q >= 0.0 && q < mc.cellLimit[a]))
    {
      std::fill(out, out + 8, 0.0f);
      return;
    }
    cell[a] = static_cast<long>(q);
    f[a] = static_cast<float>(q - double(cell[a]));
  }
  // On a voxel plane of the axis (to rounding: the ends of whole segments are): four records.
  const double q = ray.o[axis] + t * ray.d[axis] - mc.lo[axis];
  const double plane = std::round(q);
  if (std::abs(q - plane) <= 1e-6 && plane < mc.cellLimit[axis])
  {
    const long * window = records.GetWindow();
    const size_t stride[3] = { RecordBytes,
                               size_t(window[0]) * RecordBytes,
                               size_t(window[0]) * size_t(window[1]) * RecordBytes };
    const int a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;
    cell[axis] = static_cast<long>(plane);
    const int minor[2] = { a1, a2 };
    for (int a : minor)
    {
      // (a ray parallel to within 1e-9 may cross a cell's side in a brick's last cell: read the
      // brick's own, at a weight of that order)
      cell[a] = std::min(std::max(cell[a], records.GetCellLo()[a]), records.GetCellHi()[a] - 1);
    }
    const float g1 = 1.0f - f[a1], g2 = 1.0f - f[a2];
    FaceRay face;
    face.weights[0] = g1 * g2;
    face.weights[1] = f[a1] * g2;
    face.weights[2] = g1 * f[a2];
    face.weights[3] = f[a1] * f[a2];
    face.offsets[0] = 0;
    face.offsets[1] = stride[a1];
    face.offsets[2] = stride[a2];
    face.offsets[3] = stride[a1] + stride[a2];
    face.planeLo = 0;
    face.planeStride = 0;
    face.base = VShading ? reinterpret_cast<const char *>(records.GetHalves() + records.Offset(cell))
                         : reinterpret_cast<const char *>(records.GetPremultiplied() + records.Offset(cell));
    FacePlane<VShading, VF16C>(face, 0, out);
    return;
  }
  for (int a = 0; a < 3; ++a)
  {
    cell[a] = std::min(std::max(cell[a], records.GetCellLo()[a]), records.GetCellHi()[a] - 1);
  }
  if constexpr (VShading)
  {
    records.InterpolateCell<8, VF16C>(cell, f, out);
  }
  else
  {
    records.InterpolateCell<4>(cell, f, out);
    std::fill(out + 4, out + 8, 0.0f);
  }
}

/** SampleAt for a face ray: on a voxel plane, the plane's four records of \a face (to 1e-6 voxel). */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
FaceSample(const RayCastVoxelRecords & records,
           const FaceRay & face,
           const RayCastRay & ray,
           const MarchConstants & mc,
           double t,
           float out[8])
{
  const double q = face.origin + t * face.slope;
  const double plane = std::round(q);
  if (face.base && std::abs(q - plane) <= 1e-6 && plane >= 0.0 && plane < face.planes)
  {
    FacePlane<VShading, VF16C>(face, static_cast<long>(plane), out);
  }
  else
  {
    SampleAt<VShading, VF16C>(records, ray, mc, face.axis, t, out);
  }
}

/** The empty-space blocks of a face ray's column (fixed along the other two axes). */
struct FaceBlocks
{
  bool use;       // skipping applies: the column lies in the map
  long minor[2];  // the column's block along the two other axes
  long checkFrom; // segments before it lie in an occupied block already looked up

  FaceBlocks(const RayCastScene & scene, const FaceRay & face, long first)
  {
    constexpr long PadLow = RayCastVoxelRecords::PadLow;
    minor[0] = (face.cell[0] - PadLow) >> 3;
    minor[1] = (face.cell[1] - PadLow) >> 3;
    use = scene.emptySpaceSkipping && face.cell[0] >= PadLow && face.cell[1] >= PadLow &&
          minor[0] < scene.emptySpace.GetCount(face.minor[0]) && minor[1] < scene.emptySpace.GetCount(face.minor[1]);
    checkFrom = first;
  }

  /** For segment \a k between planes \a pA and \a pB (m segments per cell, the first plane
   * \a plane0, direction \a sigma): true when its cell's block is empty, \a k then the last segment
   * before the next block. */
  ITK_COLORVOLUME_ALWAYS_INLINE bool
  Skip(const RayCastScene & scene, const FaceRay & face, long m, long sigma, long plane0, long pA, long pB, long & k)
  {
    if (!use || k < checkFrom)
    {
      return false;
    }
    constexpr long PadLow = RayCastVoxelRecords::PadLow;
    const long c = std::min(pA, pB) - PadLow; // the segment's cell
    const int axis = face.axis;
    if (!(c >= 0 && (c >> 3) < scene.emptySpace.GetCount(axis)))
    {
      return false;
    }
    long b[3];
    b[axis] = c >> 3;
    b[face.minor[0]] = minor[0];
    b[face.minor[1]] = minor[1];
    // The first segment whose cell lies in the next block.
    const long next = m * (sigma > 0 ? 8 * (b[axis] + 1) + PadLow - plane0 : plane0 - PadLow - 8 * b[axis]);
    if (!scene.emptySpace.IsOccupied(b))
    {
      k = std::max(k, next - 1); // the loop's ++k lands on next
      return true;
    }
    checkFrom = next;
    return false;
  }
};

/** Where a sub-sampled march paused: at piece \a k, in cell \a c along the face's axis. */
ITK_COLORVOLUME_ALWAYS_INLINE void
PauseAt(const FaceRay & face, long k, long c, RayMarchState & state)
{
  state.next = k;
  state.cell[face.axis] = c;
  state.cell[face.minor[0]] = face.cell[0];
  state.cell[face.minor[1]] = face.cell[1];
}

/** Composites the piece [\a sA, \a sB) (ray parameters) of a segment clipped to D, or beyond it,
 * into \a acc: its ends wherever they are (\a start already holds the records at \a sA when \a
 * startAt is \a sA), its parts' length what remains of them; \a startAt becomes the piece's end
 * and \a start and \a end swap. True when the ray reached its threshold. */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
CompositeClippedPiece(const RayCastScene & scene,
                      const RayCastRay & ray,
                      const MarchConstants & mc,
                      const FaceRay & face,
                      long n,
                      const RayCastLighting & lighting,
                      double pieceStart,
                      double pieceEnd,
                      double & startAt,
                      float *& start,
                      float *& end,
                      RayAccumulation & acc)
{
  const double sA = std::max(pieceStart, ray.t0);
  const double sB = std::min(pieceEnd, ray.t1);
  if (!(sB > sA))
  {
    return false;
  }
  if (!(startAt == sA))
  {
    FaceSample<VShading, VF16C>(*scene.records, face, ray, mc, sA, start);
  }
  FaceSample<VShading, VF16C>(*scene.records, face, ray, mc, sB, end);
  startAt = sB;
  // (a cell of a longer segment holds SubSamples / n of its parts)
  const double partsHere = double(SubSamples / n);
  const SubSampleParts clippedParts{ false, 0, (sB - sA) / (partsHere * scene.sampling.unitDistance) };
  const bool stopped = (start[0] > 0.0f || end[0] > 0.0f) &&
                       (n == 1 ? CompositeSubSamples<VShading>(start, end, clippedParts, lighting, mc, acc)
                               : CompositeCellParts<VShading>(start, end, n, clippedParts, lighting, mc, acc));
  std::swap(start, end);
  return stopped;
}

/** With m segments per cell: the records on the two planes of the last cell read (once per cell),
 * and the ends of a segment between them. */
struct CellPlanes
{
  alignas(32) float planes[2][8];
  float * nearPlane = planes[0];
  float * farPlane = planes[1];
  long of = std::numeric_limits<long>::min();

  CellPlanes() = default;
  CellPlanes(const CellPlanes &) = delete;
  CellPlanes &
  operator=(const CellPlanes &) = delete;

  /** The records at the ends of part \a part of \a m of cell \a cellK, between its planes \a pA
   * and \a pB, into \a start (when \a needStart) and \a end. */
  template <bool VShading, bool VF16C>
  ITK_COLORVOLUME_ALWAYS_INLINE void
  Ends(const FaceRay & face,
       long cellK,
       long pA,
       long pB,
       long part,
       long m,
       bool needStart,
       float * start,
       float * end)
  {
    if (of != cellK)
    {
      if (of == cellK - 1)
      {
        std::swap(nearPlane, farPlane); // the last cell's far plane is this one's near plane
      }
      else
      {
        FacePlane<VShading, VF16C>(face, pA, nearPlane);
      }
      FacePlane<VShading, VF16C>(face, pB, farPlane);
      of = cellK;
    }
    const float u0 = float(part) / float(m), u1 = float(part + 1) / float(m);
    for (int c = 0; c < 8; ++c)
    {
      if (needStart)
      {
        start[c] = part == 0 ? nearPlane[c] : nearPlane[c] + (farPlane[c] - nearPlane[c]) * u0;
      }
      end[c] = part + 1 == m ? farPlane[c] : nearPlane[c] + (farPlane[c] - nearPlane[c]) * u1;
    }
  }
};

/** The sub-sampled march of an aligned ray with \a m segments per voxel or \a n voxels per
 * segment and a face (see SubSamples above). It marches by pieces q: with n = 1 the segments,
 * segment q lying in the cell between planes plane0 + sigma floor(q / m) and the next, whose four
 * records each are all a whole segment reads, its ends at (q mod m) / m and (q mod m + 1) / m of
 * the way (for m = 1 the planes); with n > 1 the cells, piece q the cell between planes plane0 +
 * sigma q and the next, which holds SubSamples / n of segment floor(q / n)'s parts. It marches
 * from \a state and stops at the first piece whose cell the scene's records do not serve (true),
 * or at the end of the ray (false, \a state done); see GeneralMarch. */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
SubSampledMarch(const RayCastScene & scene,
                const RayCastRay & ray,
                const MarchConstants & mc,
                const FaceRay & face,
                long m,
                long n,
                bool fetchAcross,
                RayMarchState & state)
{
  const RaySegments segments(ray, mc.step);
  static_assert(SubSamples == 8, "parts of 2^-3 segments");
  const SubSampleParts wholeParts{ mc.powerOfTwoSteps, mc.stepPower - 3, mc.stepOverUnit / SubSamples };
  const RayCastLighting lighting = scene.lighting; // a local copy: its floats stay in registers
  RayAccumulation acc = state.acc;
  // The records at the start of the next segment (the end of the last one), at ray parameter
  // startAt (NaN: none yet).
  alignas(32) float records[2][8];
  float * start = records[0];
  float * end = records[1];
  double startAt = std::numeric_limits<double>::quiet_NaN();
  const long sigma = face.slope > 0.0 ? 1 : -1;
  const long plane0 = std::lround(face.origin);
  const size_t planeBytes = face.planeStride, rowBytes = face.offsets[2];
  // Pieces: the segments (n = 1) or the cells (n > 1), of length pieceStep.
  const double pieceStep = n == 1 ? mc.step : mc.step / double(n);
  const long from = std::max(segments.first * n, state.next);
  const long lastPiece = segments.last * n + n - 1;
  FaceBlocks blocks(scene, face, from);
  CellPlanes planes;
  // The window's cells along the axis; segments of cells outside the grid read its first or last.
  const int axis = face.axis;
  const long cellLo = scene.records->GetCellLo()[axis], cellHi = scene.records->GetCellHi()[axis];
  const long lastCell = long(mc.cellLimit[axis]) - 1;
  bool paused = false;
  for (long k = from; k <= lastPiece; ++k)
  {
    {
      const long cellOfK = plane0 + sigma * (k >= 0 ? k / m : -((m - 1 - k) / m)) - (sigma > 0 ? 0 : 1);
      const long c = std::min(std::max(cellOfK, 0L), lastCell);
      if (!face.base || c < cellLo || c >= cellHi)
      {
        PauseAt(face, k, c, state);
        paused = true;
        break;
      }
    }
    // (the piece's segment; floor division)
    if (!segments.IsWhole(n == 1 ? k : (k >= 0 ? k / n : -((n - 1 - k) / n))))
    {
      if (CompositeClippedPiece<VShading, VF16C>(scene,
                                                 ray,
                                                 mc,
                                                 face,
                                                 n,
                                                 lighting,
                                                 double(k) * pieceStep,
                                                 double(k + 1) * pieceStep,
                                                 startAt,
                                                 start,
                                                 end,
                                                 acc))
      {
        break;
      }
      continue;
    }
    // (whole pieces have k >= 0; no division for m = 1, the usual case)
    const long cellK = m == 1 ? k : k / m, part = m == 1 ? 0 : k % m;
    const long pA = plane0 + sigma * cellK, pB = pA + sigma;
    if (blocks.Skip(scene, face, m, sigma, plane0, pA, pB, k))
    {
      continue;
    }
    if (mc.prefetch && fetchAcross && face.across)
    {
      const char * at = face.across + size_t(pB) * planeBytes;
      __builtin_prefetch(at);
      __builtin_prefetch(at + rowBytes);
    }
    const double sA = double(k) * pieceStep;
    if (__builtin_expect(m == 1, 1))
    {
      // The segment's ends are its cell's planes (the start, usually, the last segment's end).
      if (!(startAt == sA))
      {
        FacePlane<VShading, VF16C>(face, pA, start);
      }
      FacePlane<VShading, VF16C>(face, pB, end);
    }
    else
    {
      planes.template Ends<VShading, VF16C>(face, cellK, pA, pB, part, m, !(startAt == sA), start, end);
    }
    startAt = sA + pieceStep;
    if (!(start[0] > 0.0f) && !(end[0] > 0.0f))
    {
      std::swap(start, end);
      continue; // alpha >= 0 is linear between the ends: 0 all along
    }
    const bool stopped = n == 1 ? CompositeSubSamples<VShading>(start, end, wholeParts, lighting, mc, acc)
                                : CompositeCellParts<VShading>(start, end, n, wholeParts, lighting, mc, acc);
    std::swap(start, end);
    if (stopped)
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
