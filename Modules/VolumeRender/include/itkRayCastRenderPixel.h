/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastRenderPixel_h
#define itkRayCastRenderPixel_h

#include "itkRayCastGeneralMarch.h"
#include "itkRayCastSubSampledMarch.h"

namespace itk
{
namespace RayCastDetail
{
/** Casts the ray of \a pixel through \a scene: premultiplied RGBA before the background (0 where
 * the ray misses the volume). Shaded rays without shadows or specular light that run parallel to
 * an index axis with a whole number of segments per voxel take the sub-sampled march, all others
 * the general march. With \a fetchAcross the ray also prefetches the records that the ray one tile
 * to the right will read. VF16C: the caller is compiled for AVX2 or AVX-512 (F16C). */
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
RenderPixel(const RayCastScene & scene, const Index<2> & pixel, float rgba[4], bool fetchAcross)
{
  rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0.0f;
  RayCastRay ray;
  if (!ray.SetUp(scene, pixel))
  {
    return;
  }
  int sliceAxis = 0;
  long segmentsPerVoxel = 0;
  if (VShading && !scene.lighting.shadows && !scene.lighting.specularOn &&
      AlignToVoxelPlanes(ray, scene.sampling.step, sliceAxis, segmentsPerVoxel))
  {
    const MarchConstants constants(scene, ray);
    const FaceRay face = MakeFaceRay(scene, ray, constants, sliceAxis);
    if (face.base)
    {
      SubSampledMarch<VF16C>(scene, ray, constants, face, segmentsPerVoxel, fetchAcross, rgba);
      return;
    }
    // The ray's column lies outside the padded records: the general march finds no sample either.
  }
  GeneralMarch<VShading, VF16C>(scene, ray, fetchAcross, rgba);
}
} // namespace RayCastDetail
} // end namespace itk

#endif
