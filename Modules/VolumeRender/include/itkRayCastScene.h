/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastScene_h
#define itkRayCastScene_h

#include "itkRayCastCamera.h"
#include "itkRayCastClipPlanes.h"
#include "itkRayCastEmptySpaceMap.h"
#include "itkRayCastLighting.h"
#include "itkRayCastOpacityCorrection.h"
#include "itkRayCastVoxelRecords.h"

namespace itk
{
namespace RayCastDetail
{
/** Everything a ray needs, resolved once per render by ColorVolumeRayCastImageFilter: the camera,
 * the render region, the sampling, the lighting, the clip planes, the voxel records and their
 * empty-space map (both kept across renders while the inputs do not change), and the tiles'
 * prefetching. RenderPixel (itkRayCastRenderPixel.h) casts one ray through it. */
struct RayCastScene
{
  RayCastCamera camera;
  long lo[3]{}, hi[3]{}; // the render region, inclusive index bounds relative to the largest region
  RayCastSampling sampling;
  RayCastLighting lighting;
  RayCastClipPlanes clipPlanes;
  RayCastVoxelRecords records;
  RayCastEmptySpaceMap emptySpace;
  bool shading{ true };
  bool emptySpaceSkipping{ true };
  double earlyRayTerminationThreshold{ 0.99 };
  /** Rays are cast in tiles of TileSize x TileSize pixels; tileAcross is one tile to the right in
   * index space, and every fetchEvery-th ray of a tile's row prefetches the records that the ray
   * tileAcross away will read. */
  static constexpr unsigned int TileSize = 8;
  double tileAcross[3]{};
  IndexValueType fetchEvery{ 1 };
};
} // namespace RayCastDetail
} // end namespace itk

#endif
