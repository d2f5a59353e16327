/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicPhantomKernels_h
#define itkPhotographicPhantomKernels_h

#include "itkColorVolumeDispatch.h"
#include "itkIntTypes.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace itk
{
namespace PhantomDetail
{
/** A stateless 32-bit hash (the finaliser of MurmurHash3) for per-voxel noise. */
ITK_COLORVOLUME_ALWAYS_INLINE uint32_t
Hash(uint32_t h)
{
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

/** x / (2^32 - 1) for an integer x in [0, 2^32 - 1], correctly rounded, without a division: the
 * product with the rounded reciprocal and one FMA correction (Markstein). That this equals the
 * quotient has been checked for every one of the 2^32 values; the test checks a stride of them. */
ITK_COLORVOLUME_ALWAYS_INLINE double
UnitQuotient(double x)
{
  constexpr double m = 4294967295.0;
  constexpr double reciprocal = 1.0 / m;
  const double q = x * reciprocal;
  return std::fma(std::fma(-q, m, x), reciprocal, q);
}

/** The noise of channel \a c of the voxel at x on a line whose y and z hash to \a hashYZ, in
 * [-amplitude, amplitude]. */
ITK_COLORVOLUME_ALWAYS_INLINE double
Noise(IndexValueType x, uint32_t hashYZ, unsigned int c, double amplitude)
{
  const uint32_t h = Hash(uint32_t(x) * 73856093u ^ hashYZ);
  const uint32_t hc = Hash(h + c * 0x9e3779b9u);
  return amplitude * (UnitQuotient(double(hc)) * 2.0 - 1.0);
}

/** One channel of one voxel from its textured color and noise: clamped to [0, 255], rounded to
 * the nearest code for integer components, scaled to [0, 1] for floating-point ones. */
template <typename TComponent>
ITK_COLORVOLUME_ALWAYS_INLINE TComponent
Quantize(double v)
{
  v = v < 0.0 ? 0.0 : v; // std::max(0.0, v) and std::min(255.0, v), NaN-free inputs
  v = v > 255.0 ? 255.0 : v;
  if (std::numeric_limits<TComponent>::is_integer)
  {
    return static_cast<TComponent>(static_cast<int32_t>(v + 0.5)); // v + 0.5 >= 0: floor, i.e. lround
  }
  return static_cast<TComponent>(v * (1.0 / 255.0));
}

/** The colors of a line of voxels, for ColorVolumeMath::Dispatch: channel c of voxel i is
 * Quantize(color[c][i] * texture[i] + Noise(x0 + i, hashYZ, c, amplitude)), written to out[c][i]
 * (texture 1 where the tissue has no fibres: the product is then exact). */
struct PhantomColorLine
{
  template <typename TComponent>
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const double * const * color,
      const double * texture,
      SizeValueType n,
      IndexValueType x0,
      uint32_t hashYZ,
      double amplitude,
      TComponent * const * out)
  {
    const double * color0 = color[0];
    const double * color1 = color[1];
    const double * color2 = color[2];
    TComponent * out0 = out[0];
    TComponent * out1 = out[1];
    TComponent * out2 = out[2];
    const uint32_t start = uint32_t(x0);
    ITK_COLORVOLUME_INDEPENDENT_ITERATIONS
    for (uint32_t i = 0; i < uint32_t(n); ++i)
    {
      const uint32_t h = Hash((start + i) * 73856093u ^ hashYZ);
      const double t = texture[i];
      out0[i] = Quantize<TComponent>(color0[i] * t + amplitude * (UnitQuotient(double(Hash(h))) * 2.0 - 1.0));
      out1[i] =
        Quantize<TComponent>(color1[i] * t + amplitude * (UnitQuotient(double(Hash(h + 0x9e3779b9u))) * 2.0 - 1.0));
      out2[i] = Quantize<TComponent>(color2[i] * t +
                                     amplitude * (UnitQuotient(double(Hash(h + 2u * 0x9e3779b9u))) * 2.0 - 1.0));
    }
  }
};
} // namespace PhantomDetail
} // namespace itk

#endif
