/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRGBToLuvFloatCurve_h
#define itkRGBToLuvFloatCurve_h

#include "itkColorVolumePowerCurve.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace itk
{
/** The transfer curve of float RGB input to float L*u*v* (Functor::RGBToLuv) through a
 * ColorVolumeMath::PowerCurveTable: the portable code, its AVX-512 kernel (the same bits) and the
 * line that takes the exact power where the table does not cover a value.
 * \ingroup ColorVolume
 */
namespace RGBToLuvKernels
{
/** 1 / 12.92, the slope of the sRGB curve's linear segment, as a float (a product with it is
 * within 0.75 ulp of the quotient). */
constexpr float SRGBLinearSlope = static_cast<float>(1.0 / 12.92);

/** The sRGB curve's power segment starts above 0.04045: at the least float whose double is. */
inline float
SRGBPowerThreshold()
{
  static const float threshold = [] {
    float t = 0.04045f;
    while (!(static_cast<double>(t) > 0.04045))
    {
      t = std::nextafter(t, 1.0f);
    }
    return t;
  }();
  return threshold;
}

/** The linear light of the float component \a v under the sRGB curve (\a VSRGB) or a gamma
 * curve with its odd extension, through \a curve's table where it covers the value (its
 * magnitude in [2^-5, 8), every sRGB power value of in-gamut input), the sRGB linear segment as a
 * product with SRGBLinearSlope: within one ulp of ColorProfile::ToLinear, in float lanes without a
 * division. NaN reads as 0, magnitudes clamp to \a saturation. \a fallback is set where the table
 * does not cover a value that needs the power. */
template <bool VSRGB>
ITK_COLORVOLUME_ALWAYS_INLINE float
LinearizeByTable(const ColorVolumeMath::PowerCurveTable & curve,
                 float v,
                 float threshold,
                 float saturation,
                 bool & fallback)
{
  using Table = ColorVolumeMath::PowerCurveTable;
  v = (v == v) ? v : 0.0f;
  v = std::min(std::max(v, -saturation), saturation);
  if constexpr (VSRGB)
  {
    const bool power = v >= threshold;
    const float r = curve.Evaluate(v);
    fallback = fallback || (power && !(v < Table::Upper));
    return power ? r : v * SRGBLinearSlope;
  }
  else
  {
    const float a = std::fabs(v);
    const float r = curve.Evaluate(a);
    fallback = fallback || (a > 0.0f && !(a >= Table::Lower && a < Table::Upper));
    return a > 0.0f ? (v > 0.0f ? r : -r) : 0.0f;
  }
}

#if ITK_COLORVOLUME_DISPATCH
/** The constants of LinearizeCurveStepAVX512. */
struct CurveConstants16
{
  __m512 saturation, upper, lower, threshold, sign, slope;
};

/** LinearizeByTable on \a W vectors of 16 floats at \a in into \a out (the sRGB curve if \a VSRGB,
 * else a gamma curve with its odd extension), each step written for the W vectors in turn
 * (ColorVolumeMath::PowerCurveTable::EvaluateAVX512<W>); sets \a uncovered's lanes where a value
 * needs the power outside the table's range. */
template <bool VSRGB, int W>
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
LinearizeCurveStepAVX512(const ColorVolumeMath::PowerCurveTable::Registers & table,
                         const CurveConstants16 & k,
                         const float * in,
                         float * out,
                         __mmask16 & uncovered)
{
  __m512 v[W], a[W], r[W];
  for (int w = 0; w < W; ++w)
  {
    v[w] = _mm512_loadu_ps(in + 16 * w);
    // NaN to 0 and the clamp to +-saturation in one vrangeps: of v and saturation the one of
    // smaller magnitude, with v's sign (imm 0x02), zeroed where v is NaN; for every other v
    // (+-0 and +-Inf included) the bits of min(max(v, -saturation), saturation).
    v[w] = _mm512_maskz_range_ps(_mm512_cmp_ps_mask(v[w], v[w], _CMP_ORD_Q), v[w], k.saturation, 0x02);
    a[w] = VSRGB ? v[w] : _mm512_andnot_ps(k.sign, v[w]);
  }
  ColorVolumeMath::PowerCurveTable::EvaluateAVX512<W>(table, a, r);
  for (int w = 0; w < W; ++w)
  {
    __m512 result;
    if constexpr (VSRGB)
    {
      const __mmask16 power = _mm512_cmp_ps_mask(v[w], k.threshold, _CMP_GE_OQ);
      uncovered |= power & static_cast<__mmask16>(~_mm512_cmp_ps_mask(v[w], k.upper, _CMP_LT_OQ));
      result = _mm512_mask_blend_ps(power, _mm512_mul_ps(v[w], k.slope), r[w]);
    }
    else
    {
      const __mmask16 positive = _mm512_cmp_ps_mask(a[w], _mm512_setzero_ps(), _CMP_GT_OQ);
      const __mmask16 covered =
        _mm512_cmp_ps_mask(a[w], k.lower, _CMP_GE_OQ) & _mm512_cmp_ps_mask(a[w], k.upper, _CMP_LT_OQ);
      uncovered |= positive & static_cast<__mmask16>(~covered);
      result = _mm512_maskz_mov_ps(positive, _mm512_xor_ps(r[w], _mm512_and_ps(v[w], k.sign)));
    }
    _mm512_storeu_ps(out + 16 * w, result);
  }
}

/** LinearizeByTable on 16 floats at a time (the sRGB curve if \a VSRGB, else
 * a gamma curve with its odd extension): the same operations in the same order, hence the same
 * bits. Returns how many of \a count it did (a multiple of 16; the caller does the rest) and sets
 * \a fallback where a value needs the power outside the table's range. */
template <bool VSRGB>
ITK_COLORVOLUME_TARGET_AVX512 size_t
LinearizeCurveAVX512(const ColorVolumeMath::PowerCurveTable & curve,
                     const float * in,
                     float * out,
                     size_t count,
                     float threshold,
                     float slope,
                     float saturation,
                     bool & fallback)
{
  using Table = ColorVolumeMath::PowerCurveTable;
  Table::Registers table;
  curve.Load(table);
  const CurveConstants16 k{ _mm512_set1_ps(saturation), _mm512_set1_ps(Table::Upper), _mm512_set1_ps(Table::Lower),
                            _mm512_set1_ps(threshold),  _mm512_set1_ps(-0.0f),        _mm512_set1_ps(slope) };
  __mmask16 uncovered = 0;
  size_t i = 0;
  // Two vectors per step (their chains side by side: 2 % faster than one), then one at a time.
  for (; i + 32 <= count; i += 32)
  {
    LinearizeCurveStepAVX512<VSRGB, 2>(table, k, in + i, out + i, uncovered);
  }
  for (; i + 16 <= count; i += 16)
  {
    LinearizeCurveStepAVX512<VSRGB, 1>(table, k, in + i, out + i, uncovered);
  }
  fallback = fallback || uncovered != 0;
  return i;
}
#endif

/** LinearizeByTable over \a count floats (interleaved components), \a in to \a out, on the
 * AVX-512 level 16 at a time (LinearizeCurveAVX512, the same bits); the values the table does not
 * cover are then \a exact's (the power in double). */
template <bool VSRGB, typename TExact>
ITK_COLORVOLUME_ALWAYS_INLINE void
LinearizeCurveLine(const ColorVolumeMath::PowerCurveTable & curve,
                   const float * __restrict in,
                   float * __restrict out,
                   size_t count,
                   float saturation,
                   const TExact & exact)
{
  const float threshold = SRGBPowerThreshold();
  size_t start = 0;
  bool fallback = false;
#if ITK_COLORVOLUME_DISPATCH
  if (ColorVolumeMath::GetInstructionSet() == ColorVolumeMath::InstructionSet::AVX512)
  {
    start = LinearizeCurveAVX512<VSRGB>(curve, in, out, count, threshold, SRGBLinearSlope, saturation, fallback);
  }
#endif
  for (size_t i = start; i < count; ++i)
  {
    out[i] = LinearizeByTable<VSRGB>(curve, in[i], threshold, saturation, fallback);
  }
  if (fallback)
  {
    for (size_t i = 0; i < count; ++i)
    {
      bool here = false;
      LinearizeByTable<VSRGB>(curve, in[i], threshold, saturation, here);
      if (here)
      {
        out[i] = exact(in[i]);
      }
    }
  }
}
} // namespace RGBToLuvKernels
} // end namespace itk

#endif
