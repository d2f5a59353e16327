/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeMath_h
#define itkColorVolumeMath_h

#include <cstdint>
#include <cstring>

namespace itk
{
/** Small numerical kernels shared by the ColorVolume filters. They are written as plain
 * branch-free code so that loops calling them vectorise.
 * \ingroup ColorVolume
 */
namespace ColorVolumeMath
{
/** CIE constants, exactly: epsilon = (6/29)^3, kappa = (29/3)^3. */
constexpr double CIEEpsilon = 216.0 / 24389.0;
constexpr double CIEKappa = 24389.0 / 27.0;

/** Cube root of a positive, normal float \a x. A bit-level first guess (x's bits, as an integer,
 * divided by 3 through a float multiply so that it vectorises with plain SSE2) is refined by two
 * Halley steps; the relative error is below 2e-7, the same as a correctly rounded cube root to
 * within two ulps. Callers clamp the argument to a positive range first (L* only needs x >= epsilon). */
inline float
FastCbrt(float x)
{
  int32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  bits = static_cast<int32_t>(static_cast<float>(bits) * (1.0f / 3.0f)) + 709921077;
  float y;
  std::memcpy(&y, &bits, sizeof(y));
  float y3 = y * y * y;
  y = y * (y3 + 2.0f * x) / (2.0f * y3 + x);
  y3 = y * y * y;
  y = y * (y3 + 2.0f * x) / (2.0f * y3 + x);
  return y;
}

/** Cube root of a positive double \a x with x in float's normal range: the float result refined
 * by one more Halley step in double (relative error below 1e-15). */
inline double
FastCbrt(double x)
{
  double y = static_cast<double>(FastCbrt(static_cast<float>(x)));
  const double y3 = y * y * y;
  y = y * (y3 + 2.0 * x) / (2.0 * y3 + x);
  return y;
}

} // end namespace ColorVolumeMath

/** Helpers shared by the ColorVolume neighbourhood filters. \ingroup ColorVolume */
namespace ColorVolumeDetail
{
/** Sets \a input's requested region to \a outputRequested padded by \a radius along every axis and
 * cropped to the input's largest region (beyond it the filters' boundary rules apply). */
template <typename TInputImage, typename TRegion>
void
PadAndCropRequestedRegion(TInputImage * input, const TRegion & outputRequested, unsigned int radius)
{
  if (input == nullptr)
  {
    return;
  }
  typename TInputImage::RegionType requested = outputRequested;
  requested.PadByRadius(radius);
  requested.Crop(input->GetLargestPossibleRegion());
  input->SetRequestedRegion(requested);
}
} // end namespace ColorVolumeDetail
} // end namespace itk

#endif
