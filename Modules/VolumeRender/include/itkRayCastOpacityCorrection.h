/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastOpacityCorrection_h
#define itkRayCastOpacityCorrection_h

#include "itkColorVolumeFastMath.h"
#include "itkRayCastMath.h"

#include <cmath>
#include <cstdint>
#include <cstring>

namespace itk
{
namespace RayCastDetail
{
/** 1 - (1 - alpha)^(2^k) for |k| <= 4 without exp or log, and without cancellation: squaring is
 * 1 - (1 - b)^2 = b (2 - b); a square root is 1 - sqrt(1 - b) = b / (1 + sqrt(1 - b)). For steps of
 * 1/16 ... 16 opacity unit distances (2 ... 1/2 samples per voxel and the 1/16-voxel reference). */
inline float
CorrectOpacityPowerOfTwo(float alpha, int k)
{
  float b = alpha;
  for (; k > 0; --k)
  {
    b = b * (2.0f - b);
  }
  for (; k < 0; ++k)
  {
    b = b / (1.0f + std::sqrt(1.0f - b));
  }
  return b;
}

/** The k with l / d0 = 2^k (within rounding) for |k| <= 4, else 0 and false. */
inline bool
PowerOfTwoExponent(double lengthOverUnit, int & k)
{
  for (k = -4; k <= 4; ++k)
  {
    if (std::abs(lengthOverUnit - std::ldexp(1.0, k)) <= 1e-12 * std::ldexp(1.0, k))
    {
      return true;
    }
  }
  k = 0;
  return false;
}

/** Opacity for a segment of length l: 1 - (1 - alpha)^(l / d0), stably. */
inline double
CorrectOpacity(double alpha, double lengthOverUnit)
{
  if (alpha >= 1.0)
  {
    return 1.0;
  }
  return -std::expm1(lengthOverUnit * std::log1p(-alpha));
}

/** CorrectOpacity of a float \a alpha as the caster's marches take it: with y = l log2(1 - alpha)
 * (FastLog2OnePlus of -alpha below 1/4, FastLog2 of 1 - alpha, then exact, above), 1 - 2^y from the series of 2^y - 1
 * where y > -1/2 (no cancellation for small opacities) and from FastExp2 below; 1 for alpha >= 1. Relative error below
 * 4e-15 before the rounding to float, so the float nearest the exact value except next to a tie (tested). Plain
 * branch-free code that vectorises (std::expm1 and std::log1p were two calls per part wherever segments are not 2^k
 * unit distances long, or are clipped), the same bits on every dispatch level (std::fma is one correctly rounded
 * operation on each). */
ITK_COLORVOLUME_ALWAYS_INLINE float
CorrectOpacityFast(float alpha, double lengthOverUnit)
{
  // (log2(1 - alpha) from alpha itself below 1/4, where 1 - alpha in double may round)
  const double keep = 1.0 - double(alpha);
  const double log2Keep = alpha < 0.25f ? ColorVolumeMath::FastLog2OnePlus(-double(alpha))
                                        : ColorVolumeMath::FastLog2(keep > 0.0 ? keep : 1.0);
  const double y = lengthOverUnit * log2Keep;
  // 2^y - 1 = y Exp2MinusOneOver(y) for |y| <= 1/2, without cancellation
  const double a = y > -0.5 ? -(ColorVolumeMath::Exp2MinusOneOver(y) * y) : 1.0 - ColorVolumeMath::FastExp2(y);
  return alpha >= 1.0f ? 1.0f : static_cast<float>(a);
}

/** CorrectOpacity of four parts' \a alpha in [0, 1] at once, in float, for the parts of a march whose length over
 * the unit distance \a lengthOverUnit is no power of two (and for parts cut by the edge of D): y = l log2(1 - alpha),
 * then 1 - 2^y. log2(1 - alpha) = k + log2(m) with 1 - alpha = m 2^k, m in [sqrt(1/2), sqrt(2)), from the series of
 * atanh(s), s = (m - 1) / (m + 1) (|s| <= 0.172: five terms, 2e-9); where 1 - alpha >= sqrt(1/2) from d = -alpha
 * itself (s = d / (2 + d)), so that small opacities keep their relative precision where 1 - alpha rounds. 2^y = 2^n 2^f
 * with n the nearest integer and f in [-1/2, 1/2], 2^f - 1 from its series (seven terms, 2e-8), and 1 - 2^y =
 * (1 - 2^n) - 2^n (2^f - 1): for n = 0 without cancellation. Relative error below 2^-20 (a few ulps; tested), the
 * same bits on every dispatch level (the project compiles without floating-point contraction), four lanes of plain
 * vector arithmetic: a fraction of the cost of the double-precision CorrectOpacityFast per part. */
ITK_COLORVOLUME_ALWAYS_INLINE Float4
CorrectOpacity4(Float4 alpha, float lengthOverUnit)
{
  using Int4 = int32_t __attribute__((vector_size(16)));
  const Float4 ones = { 1.0f, 1.0f, 1.0f, 1.0f };
  const auto opaque = alpha >= 1.0f;
  alpha = opaque ? Float4{} : alpha; // (opaque lanes: 1 at the end)
  // 1 - alpha = m 2^k: k from the exponent of 1 - alpha over sqrt(1/2) (its bits 0x3f3504f3).
  const Float4 keep = ones - alpha;
  Int4 bits;
  std::memcpy(&bits, &keep, sizeof(bits));
  const Int4 k = (bits - 0x3f3504f3) >> 23;
  const Int4 mBits = bits - (k << 23);
  Float4 m;
  std::memcpy(&m, &mBits, sizeof(m));
  const auto nearOne = alpha < 0.29289322f; // 1 - alpha >= sqrt(1/2): k = 0, m - 1 = -alpha
  const Float4 s = (nearOne ? -alpha : m - 1.0f) / (nearOne ? 2.0f - alpha : m + 1.0f);
  const Float4 z = s * s;
  // log2(m) = (2 / ln 2) (s + s^3 / 3 + s^5 / 5 + s^7 / 7 + s^9 / 9)
  Float4 series = 0.32059890f * z + 0.41219858f;
  series = series * z + 0.57707802f;
  series = series * z + 0.96179669f;
  series = series * z + 2.88539008f;
  Float4 kf;
  for (int j = 0; j < 4; ++j)
  {
    kf[j] = static_cast<float>(k[j]);
  }
  Float4 y = lengthOverUnit * (kf + s * series);
  y = y > -100.0f ? y : Float4{ -100.0f, -100.0f, -100.0f, -100.0f };
  // y = n + f (n = y rounded to the nearest integer: exact, |y| <= 100)
  constexpr float Round = 0x1.8p23f;
  const Float4 n = (y + Round) - Round;
  const Float4 f = y - n;
  // 2^f - 1 = sum (f ln 2)^i / i!, i = 1 ... 7
  Float4 q = 1.5252734e-05f * f + 1.5403530e-04f;
  q = q * f + 1.3333558e-03f;
  q = q * f + 9.6181291e-03f;
  q = q * f + 5.5504109e-02f;
  q = q * f + 2.4022651e-01f;
  q = q * f + 6.9314718e-01f;
  const Float4 exp2fMinus1 = q * f;
  Int4 nBits;
  for (int j = 0; j < 4; ++j)
  {
    nBits[j] = (static_cast<int32_t>(n[j]) + 127) << 23;
  }
  Float4 pow2n;
  std::memcpy(&pow2n, &nBits, sizeof(pow2n));
  const Float4 a = (ones - pow2n) - pow2n * exp2fMinus1;
  return opaque ? ones : a;
}

/** The sampling of the rays: the step d between samples and the distance d0 over which the
 * opacity values are given (both mm), and whether whole segments are 2^k unit distances long
 * (|k| <= 4), so that their opacity correction needs no exp or log. */
struct RayCastSampling
{
  double step{ 1.0 };
  double unitDistance{ 1.0 };
  int stepPower{ 0 }; // step / unitDistance = 2^stepPower when powerOfTwoSteps
  bool powerOfTwoSteps{ true };

  /** \a sampleDistance and \a opacityUnitDistance as the filter's parameters (0: \a smallestSpacing). */
  void
  Set(double sampleDistance, double opacityUnitDistance, double smallestSpacing)
  {
    step = sampleDistance > 0.0 ? sampleDistance : smallestSpacing;
    unitDistance = opacityUnitDistance > 0.0 ? opacityUnitDistance : smallestSpacing;
    powerOfTwoSteps = PowerOfTwoExponent(step / unitDistance, stepPower);
  }
};
} // namespace RayCastDetail
} // end namespace itk

#endif
