/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastOpacityCorrection_h
#define itkRayCastOpacityCorrection_h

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
