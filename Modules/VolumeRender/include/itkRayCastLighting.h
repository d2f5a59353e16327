/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastLighting_h
#define itkRayCastLighting_h

#include "itkRayCastHalfFloat.h"
#include "itkRayCastMath.h"

#include <algorithm>
#include <cmath>

namespace itk
{
namespace RayCastDetail
{
/** The lighting parameters of a render, resolved: one directional light (a headlight or a given
 * direction), ambient + Lambert diffuse (+ Blinn-Phong specular) coefficients, and shadows.
 *
 * The lit term of a sample whose interpolated unit normals n (records' units, times HalfScale)
 * have length m = |n| <= 1 is max(0, n . l) + (1 - m): the interpolated Lambert term where the
 * voxels' normals agree, full light (as if facing it) where they vanish (homogeneous material)
 * or disagree (noise), blended smoothly, so that the lit term varies along a ray as smoothly as
 * the color. Renormalising the interpolated gradient instead would make the lit term jump with
 * whichever corner has the largest gradient. Specular: m (n . h / m)^power. */
struct RayCastLighting
{
  double towards[3]{};   // unit vector toward the light, physical
  double indexStep[3]{}; // one sample step toward the light, in continuous index space (shadows)
  float light[3]{};      // towards, in float
  float ambient{ 0.3f };
  float diffuse{ 0.7f };
  float specular{ 0.0f };
  float specularPower{ 20.0f };
  bool specularOn{ false }; // the specular coefficient is not 0 (in double)
  bool shadows{ false };

  /** Resolves the parameters: the light travels along \a lightDirection, or with the headlight
   * along the camera's \a forward; \a step and \a physicalToIndex give the shadow rays' steps. */
  void
  Set(bool headlight,
      const double lightDirection[3],
      const double forward[3],
      double ambientCoefficient,
      double diffuseCoefficient,
      double specularCoefficient,
      double power,
      bool castShadows,
      double step,
      const double physicalToIndex[3][3])
  {
    for (int k = 0; k < 3; ++k)
    {
      towards[k] = headlight ? -forward[k] : -lightDirection[k];
    }
    if (!headlight)
    {
      Normalize(towards);
    }
    const double lightStep[3] = { towards[0] * step, towards[1] * step, towards[2] * step };
    MatVec(physicalToIndex, lightStep, indexStep);
    for (int k = 0; k < 3; ++k)
    {
      light[k] = float(towards[k]);
    }
    ambient = float(ambientCoefficient);
    diffuse = float(diffuseCoefficient);
    specular = float(specularCoefficient);
    specularPower = float(power);
    specularOn = specularCoefficient != 0.0;
    shadows = castShadows;
  }

  /** The Blinn-Phong halfway vector of a ray with physical direction \a dir (0 without specular). */
  void
  Halfway(const double dir[3], float half[3]) const
  {
    half[0] = half[1] = half[2] = 0.0f;
    if (specularOn)
    {
      double halfway[3] = { towards[0] - dir[0], towards[1] - dir[1], towards[2] - dir[2] };
      Normalize(halfway);
      for (int c = 0; c < 3; ++c)
      {
        half[c] = float(halfway[c]);
      }
    }
  }

  /** Lights the color \a rgb of a sample with interpolated normal \a n (records' units) and
   * halfway vector \a half, attenuated by \a shadow. */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  Shade(const float n[3], const float half[3], float shadow, float rgb[3]) const
  {
    constexpr float normThreshold = 1e-6f * HalfScale; // below it no specular direction (|n| < 1e-6)
    const float norm2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    const float m = std::min(1.0f, std::sqrt(norm2) * (1.0f / HalfScale));
    const float lambert =
      1.0f - m + std::max(0.0f, (n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) * (1.0f / HalfScale));
    float highlight = 0.0f;
    if (specular != 0.0f && norm2 > normThreshold * normThreshold)
    {
      const float inverseNorm = 1.0f / std::sqrt(norm2);
      highlight =
        m * std::pow(std::max(0.0f, (n[0] * half[0] + n[1] * half[1] + n[2] * half[2]) * inverseNorm), specularPower);
    }
    const float lit = ambient + diffuse * lambert * shadow;
    for (int c = 0; c < 3; ++c)
    {
      rgb[c] = rgb[c] * lit + specular * highlight * shadow;
    }
  }

  /** The lit term ambient + diffuse (max(0, n . l) + 1 - |n|) of four samples without shadows or
   * specular light, their normals' components in \a nx, \a ny, \a nz (records' units). */
  ITK_COLORVOLUME_ALWAYS_INLINE Float4
  Lit4(Float4 nx, Float4 ny, Float4 nz) const
  {
    const Float4 ones = { 1.0f, 1.0f, 1.0f, 1.0f };
    Float4 m = Sqrt4(nx * nx + ny * ny + nz * nz) * (1.0f / HalfScale);
    m = m < 1.0f ? m : ones;
    Float4 cosine = (nx * light[0] + ny * light[1] + nz * light[2]) * (1.0f / HalfScale);
    cosine = cosine > 0.0f ? cosine : Float4{};
    return ambient + diffuse * ((1.0f - m) + cosine);
  }
};
} // namespace RayCastDetail
} // end namespace itk

#endif
