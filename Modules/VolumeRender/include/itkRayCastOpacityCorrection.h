/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastOpacityCorrection_h
#define itkRayCastOpacityCorrection_h

#include "itkColorVolumeFastMath.h"

#include <cmath>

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
  // 2^y - 1 = sum (y ln 2)^k / k!, k = 1 ... 13 (the first term left out is below 1e-17 of the sum
  // for |y| <= 1/2)
  double q = 1.3691488853904124e-12;
  q = std::fma(q, y, 2.5678435993488203e-11);
  q = std::fma(q, y, 4.4455382718708114e-10);
  q = std::fma(q, y, 7.0549116208011233e-09);
  q = std::fma(q, y, 1.0178086009239699e-07);
  q = std::fma(q, y, 1.3215486790144309e-06);
  q = std::fma(q, y, 1.5252733804059841e-05);
  q = std::fma(q, y, 1.5403530393381609e-04);
  q = std::fma(q, y, 1.3333558146428443e-03);
  q = std::fma(q, y, 9.6181291076284772e-03);
  q = std::fma(q, y, 5.5504108664821580e-02);
  q = std::fma(q, y, 2.4022650695910071e-01);
  q = std::fma(q, y, 6.9314718055994531e-01);
  const double a = y > -0.5 ? -(q * y) : 1.0 - ColorVolumeMath::FastExp2(y);
  return alpha >= 1.0f ? 1.0f : static_cast<float>(a);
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
