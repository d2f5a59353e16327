/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastRenderPixel_h
#define itkRayCastRenderPixel_h

#include "itkRayCastAxialPartMarch.h"
#include "itkRayCastPartMarch.h"
#include "itkRayCastGeneralMarch.h"

namespace itk
{
namespace RayCastDetail
{
/** Marches the ray of \a pixel through \a scene from \a state: true when it stopped at the edge
 * of the scene's records' window (\a state says where, and a march resumed there continues it
 * exactly), false when it is done (\a state.acc is then its premultiplied RGBA before the
 * background: 0 where the ray misses the volume). Rays without shadows or specular light that
 * run parallel to an index axis with segments of at most SubSamples voxels along it take the
 * axial march: those with a whole number of segments per voxel, or 2, 4 or 8 voxels per segment,
 * always, their sample grid moved onto the voxel planes (AlignToVoxelPlanes); the others with the
 * scene's obliqueSubSampling and without cell-face pieces. Other rays without them whose segments
 * span at most a voxel along each axis take the part march (with obliqueSubSampling); all others
 * the general march. With \a fetchAcross the ray also prefetches the records that the ray one tile
 * to the right will read. VF16C: the caller is compiled for AVX2 or AVX-512 (F16C). */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
MarchPixel(const RayCastScene & scene, const Index<2> & pixel, RayMarchState & state, bool fetchAcross)
{
  RayCastRay ray;
  if (!ray.SetUp(scene, pixel))
  {
    state.done = true;
    return false;
  }
  const bool parts = !VShading || (!scene.lighting.shadows && !scene.lighting.specularOn);
  int axis = 0;
  if (parts && AxisParallel(ray, axis) && AxialMarched(ray, axis, scene.sampling.step))
  {
    const bool aligned = AlignToVoxelPlanes(ray, axis, scene.sampling.step);
    if (aligned || (scene.obliqueSubSampling && !scene.cellFacePieces))
    {
      const MarchConstants constants(scene, ray);
      const FaceRay face = MakeFaceRay(scene, ray, constants, axis);
      if (face.column)
      {
        return AxialPartMarch<VShading, VF16C>(scene, ray, constants, face, fetchAcross, state);
      }
      // (the ray's column lies outside the padded records: the general march finds no sample either)
      return GeneralMarch<VShading, VF16C>(scene, ray, fetchAcross, state);
    }
  }
  if (parts && scene.obliqueSubSampling && PartMarched(ray, scene.sampling.step))
  {
    return PartMarch<VShading, VF16C>(scene, ray, fetchAcross, state);
  }
  return GeneralMarch<VShading, VF16C>(scene, ray, fetchAcross, state);
}

/** Casts the whole ray of \a pixel through \a scene, whose records' window is the whole padded
 * grid: premultiplied RGBA before the background (0 where the ray misses the volume). */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
RenderPixel(const RayCastScene & scene, const Index<2> & pixel, float rgba[4], bool fetchAcross)
{
  RayMarchState state;
  MarchPixel<VShading, VF16C>(scene, pixel, state, fetchAcross);
  rgba[0] = state.acc.C[0];
  rgba[1] = state.acc.C[1];
  rgba[2] = state.acc.C[2];
  rgba[3] = state.acc.A;
}
} // namespace RayCastDetail
} // end namespace itk

#endif
