/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastShadowMarch_h
#define itkRayCastShadowMarch_h

#include "itkRayCastScene.h"

namespace itk
{
namespace RayCastDetail
{
/** The shadow march: the transmittance from continuous index \a p toward the light, stepping by
 * the sample distance through the records' alpha, or in a render in bricks the whole render
 * region's alpha beside them (the same bits; what the clip planes cut away casts no shadow;
 * the march ends where the transmittance falls below 1e-4, which counts as 0). */
inline double
ShadowTransmittance(const RayCastScene & scene, const double p[3])
{
  const double * lightStep = scene.lighting.indexStep;
  double transmittance = 1.0;
  const double stepOverUnit = scene.sampling.step / scene.sampling.unitDistance;
  for (int k = 1;; ++k)
  {
    const double q[3] = { p[0] + k * lightStep[0], p[1] + k * lightStep[1], p[2] + k * lightStep[2] };
    bool inside = true;
    for (int a = 0; a < 3; ++a)
    {
      inside = inside && q[a] >= double(scene.lo[a] - 1) && q[a] <= double(scene.hi[a] + 1) && q[a] >= 0.0 &&
               q[a] <= double(scene.camera.volumeHi[a]);
    }
    if (!inside)
    {
      break;
    }
    if (!scene.clipPlanes.Inside(q))
    {
      continue; // cut away: casts no shadow
    }
    float sample[1];
    if (scene.shadowAlpha)
    {
      scene.shadowAlpha->Interpolate(q, sample);
    }
    else
    {
      scene.records->Interpolate<1>(q, sample);
    }
    const double alpha = double(sample[0]) * (1.0 / double(HalfScale));
    if (alpha > 0.0)
    {
      transmittance *= 1.0 - CorrectOpacity(alpha, stepOverUnit);
      if (transmittance < 1e-4)
      {
        return 0.0;
      }
    }
  }
  return transmittance;
}
} // namespace RayCastDetail
} // end namespace itk

#endif
