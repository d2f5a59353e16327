/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastFaceRay_h
#define itkRayCastFaceRay_h

#include "itkRayCastRay.h"
#include "itkRayCastSubSampleCompositing.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace itk
{
namespace RayCastDetail
{
/** Rays parallel to an index axis (within 1e-9 of its direction), which the axial march
 * (itkRayCastAxialPartMarch.h) takes: their cell and fractions along the other two axes are fixed,
 * so the records of each voxel plane they cross are the bilinear interpolation of four records with
 * weights fixed for the ray (FaceRay, FacePlane), and the trilinear interpolant is linear between
 * two planes. Either kind of record (eight halves with shading, four floats without) is 16 bytes. */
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

/** Whether the axial march takes \a ray, parallel to index axis \a axis: its segments span at most
 * SubSamples voxels along it, so that each part lies within a voxel. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
AxialMarched(const RayCastRay & ray, int axis, double step)
{
  return std::abs(ray.d[axis]) * step <= double(SubSamples) * (1.0 + 1e-9);
}

/** Whether \a ray, parallel to index axis \a axis, has a whole number of segments per voxel along
 * it, or 2, 4 or 8 voxels per segment; then its origin is moved along it onto a voxel plane of that
 * axis, so that the segments' ends (or the voxel planes inside them) and its parts' ends lie on
 * voxel planes: each part within one cell. */
ITK_COLORVOLUME_ALWAYS_INLINE bool
AlignToVoxelPlanes(RayCastRay & ray, int axis, double step)
{
  const double along = std::abs(ray.d[axis]);
  const double perVoxel = 1.0 / (along * step); // segments per voxel along the ray
  const double whole = std::round(perVoxel);
  const double perSegment = along * step; // voxels per segment
  const double voxels = std::round(perSegment);
  const bool aligned =
    (whole >= 1.0 && std::abs(perVoxel - whole) <= 1e-9 * perVoxel) ||
    ((voxels == 2.0 || voxels == 4.0 || voxels == 8.0) && std::abs(perSegment - voxels) <= 1e-9 * perSegment);
  if (aligned)
  {
    ray.Shift((std::round(ray.o[axis]) - ray.o[axis]) / ray.d[axis]);
  }
  return aligned;
}

/** The FaceRay of a ray parallel to index axis \a sliceAxis; column is false where the ray's column lies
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

/** The empty-space blocks of a face ray's column (fixed along the other two axes). */
struct FaceBlocks
{
  bool use;      // skipping applies: the column lies in the map
  long minor[2]; // the column's block along the two other axes

  FaceBlocks(const RayCastScene & scene, const FaceRay & face)
  {
    constexpr long PadLow = RayCastVoxelRecords::PadLow;
    minor[0] = (face.cell[0] - PadLow) >> 3;
    minor[1] = (face.cell[1] - PadLow) >> 3;
    use = scene.emptySpaceSkipping && face.cell[0] >= PadLow && face.cell[1] >= PadLow &&
          minor[0] < scene.emptySpace.GetCount(face.minor[0]) && minor[1] < scene.emptySpace.GetCount(face.minor[1]);
  }
};

/** Where an axial march paused: at part \a k, in cell \a c along the face's axis. */
ITK_COLORVOLUME_ALWAYS_INLINE void
PauseAt(const FaceRay & face, long k, long c, RayMarchState & state)
{
  state.next = k;
  state.cell[face.axis] = c;
  state.cell[face.minor[0]] = face.cell[0];
  state.cell[face.minor[1]] = face.cell[1];
}
} // namespace RayCastDetail
} // end namespace itk

#endif
