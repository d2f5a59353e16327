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
#include "itkMath.h"

#include <cmath>
#include <cstdint>
#include <cstring>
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

/** sin(2 pi y) for finite y with |y| < 2^50, as plain branch-free code that vectorises (std::sin
 * is a call per value): r = y minus its nearest integer, in [-1/2, 1/2] (exactly), folded into
 * [-1/4, 1/4] by sin(2 pi r) = sin(2 pi (+-1/2 - r)) (exactly), then the Taylor series of sin x
 * at x = 2 pi r in [-pi/2, pi/2] to x^19 (the first term left out is below 3e-16). Absolute error
 * below 1e-15 (tested against std::sin). */
ITK_COLORVOLUME_ALWAYS_INLINE double
SinTwoPi(double y)
{
  constexpr double round = 0x1.8p52; // y + 1.5 * 2^52 rounds y to an integer
  const double n = (y + round) - round;
  double r = y - n;
  r = r > 0.25 ? 0.5 - r : (r < -0.25 ? -0.5 - r : r);
  const double x = r * (2.0 * itk::Math::pi);
  const double z = x * x;
  // (-1)^k / (2k + 1)!, k = 9 ... 1
  double p = -8.22063524662433e-18;
  p = std::fma(p, z, 2.8114572543455206e-15);
  p = std::fma(p, z, -7.647163731819816e-13);
  p = std::fma(p, z, 1.6059043836821613e-10);
  p = std::fma(p, z, -2.505210838544172e-08);
  p = std::fma(p, z, 2.7557319223985893e-06);
  p = std::fma(p, z, -1.984126984126984e-04);
  p = std::fma(p, z, 8.333333333333333e-03);
  p = std::fma(p, z, -1.6666666666666666e-01);
  return std::fma(x * z, p, x);
}

/** The fibre texture of a muscle voxel at (p0, p1): a sine across the fibres, whose normal in the
 * axial plane is \a normal, with the given period. */
ITK_COLORVOLUME_ALWAYS_INLINE double
FibreTexture(double p0, double p1, const double * normal, double period)
{
  return 1.0 + 0.15 * SinTwoPi((p0 * normal[0] + p1 * normal[1]) / period);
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
  Run(const double * const * color, // 3 rows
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
/** What PhantomLine needs of a line: its labels, geometry and noise, work rows of n values, and
 * where its colors and labels go. */
template <typename TComponent, typename TLabel>
struct PhantomLineArgs
{
  const uint8_t * labels;
  SizeValueType n;
  IndexValueType x0;
  double origin0, spacing0, p1, period;
  const double (*normals)[2]; ///< across the fibres of each muscle label
  uint8_t firstMuscle, lastMuscle;
  const unsigned char (*colors)[3]; ///< per label
  uint32_t hashYZ;
  double amplitude;
  double * texture;
  double * color[3];
  TComponent * channel[3];
  TComponent * rgb; ///< n packed RGB pixels
  TLabel * labelOut;
};

/** A line of the phantom from its labels, for ColorVolumeMath::Dispatch: run by run of one
 * tissue, its color and, where there is muscle, the fibre texture (a sine across the fibres);
 * then PhantomColorLine, and the three channels packed into RGB pixels. */
struct PhantomLine
{
  template <typename TComponent, typename TLabel>
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const PhantomLineArgs<TComponent, TLabel> * a)
  {
    // Local copies: the byte stores below may alias anything, *a included.
    const SizeValueType n = a->n;
    const uint8_t * labels = a->labels;
    double * texture = a->texture;
    TLabel * labelOut = a->labelOut;
    for (SizeValueType i = 0; i < n;)
    {
      const uint8_t label = labels[i];
      SizeValueType end = i + 1;
      const uint64_t eight = 0x0101010101010101ull * label; // eight voxels of this label
      uint64_t word = 0;
      while (end + 8 <= n && (std::memcpy(&word, labels + end, 8), word == eight))
      {
        end += 8;
      }
      while (end < n && labels[end] == label)
      {
        ++end;
      }
      for (unsigned int c = 0; c < 3; ++c)
      {
        const double value = double(a->colors[label][c]);
        double * row = a->color[c];
        for (SizeValueType j = i; j < end; ++j)
        {
          row[j] = value;
        }
      }
      if (label >= a->firstMuscle && label <= a->lastMuscle)
      {
        const double * nrm = a->normals[label - a->firstMuscle];
        for (SizeValueType j = i; j < end; ++j)
        {
          const double p0 = a->origin0 + double(a->x0 + IndexValueType(j)) * a->spacing0;
          texture[j] = FibreTexture(p0, a->p1, nrm, a->period);
        }
      }
      else
      {
        for (SizeValueType j = i; j < end; ++j)
        {
          texture[j] = 1.0;
        }
      }
      for (SizeValueType j = i; j < end; ++j)
      {
        labelOut[j] = static_cast<TLabel>(label);
      }
      i = end;
    }
    PhantomColorLine::Run(a->color, a->texture, n, a->x0, a->hashYZ, a->amplitude, a->channel);
    const TComponent * c0 = a->channel[0];
    const TComponent * c1 = a->channel[1];
    const TComponent * c2 = a->channel[2];
    TComponent * rgb = a->rgb;
    for (SizeValueType i = 0; i < n; ++i)
    {
      rgb[3 * i] = c0[i];
      rgb[3 * i + 1] = c1[i];
      rgb[3 * i + 2] = c2[i];
    }
  }
};
} // namespace PhantomDetail
} // namespace itk

#endif
