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
#include "itkRayCastShadowAlpha.h"
#include "itkRayCastVoxelRecords.h"

namespace itk
{
namespace RayCastDetail
{
/** Everything a ray needs, resolved once per render by ColorVolumeRayCastImageFilter: the camera,
 * the render region, the sampling, the lighting, the clip planes, the voxel records a ray may read
 * now (the whole padded grid, or one brick of it: a window) and the empty-space map (kept across
 * renders while the inputs do not change), and the tiles' prefetching. RenderPixel
 * (itkRayCastRenderPixel.h) casts one ray through it, or the part of it in the records' window. */
struct RayCastScene
{
  RayCastCamera camera;
  long lo[3]{}, hi[3]{}; // the render region, inclusive index bounds relative to the largest region
  RayCastSampling sampling;
  RayCastLighting lighting;
  RayCastClipPlanes clipPlanes;
  const RayCastVoxelRecords * records{ nullptr };
  /** What shadow rays read when the records are a brick (null: the records, whole). */
  const RayCastShadowAlpha * shadowAlpha{ nullptr };
  RayCastEmptySpaceMap emptySpace;
  bool shading{ true };
  bool emptySpaceSkipping{ true };
  bool obliqueSubSampling{ true }; // rays off the axes marched part by part (itkRayCastPartMarch.h)
  bool cellFacePieces{ false };    // and their parts cut at the faces of cells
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
