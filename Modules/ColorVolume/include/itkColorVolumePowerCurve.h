/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumePowerCurve_h
#define itkColorVolumePowerCurve_h

#include "itkColorVolumeFastMath.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace itk
{
namespace ColorVolumeMath
{
/** \class PowerCurveTable
 * \brief f(v) = ((v + Offset) / (1 + Offset))^Gamma for float v in [2^-5, 8), in float, as a
 * table of 32 polynomials: a color profile's transfer curve for float input (the sRGB curve's
 * power segment with Offset 0.055 and Gamma 2.4, a pure gamma curve with Offset 0).
 *
 * The interval of v is read from v's bits 21-25 (the last three bits of the exponent and the
 * first two of the mantissa: 8 binades of 4 intervals each, so every float maps to an interval
 * and the lookup needs no range check). On each interval f is its Taylor polynomial of degree 6
 * about the interval's center c, in d = v - c (exact: v and c are within a factor of two), with
 * the constant and linear terms held as two floats each (high and low part), so that only the
 * last two steps round at f's own scale. Evaluate is seven fused multiply-adds and one add.
 * Its error: the Taylor remainder (below 2^-27 of f where IsAccurate, checked at construction
 * from the remainder's series), the steps' roundings (about 0.3 ulp) and the final rounding
 * (0.5 ulp): every value within one ulp of f, a faithful rounding. Measured over every float
 * of the range against the double power: at most 0.78 ulp for the sRGB curve (95 % of values
 * correctly rounded), 0.79 ulp for gamma 2.2 (tested).
 *
 * In float lanes it costs a fraction of ColorVolumeMath::FastPow in double lanes: on the
 * AVX-512 level each coefficient lookup is one two-register permute (EvaluateAVX512). Every
 * level gives the same bits (std::fma is one correctly rounded operation on each).
 * \ingroup ColorVolume
 */
class PowerCurveTable
{
public:
  static constexpr unsigned int Intervals = 32;
  static constexpr unsigned int Degree = 6;
  /** The range the table covers, [Lower, Upper). */
  static constexpr float Lower = 0x1p-5f;
  static constexpr float Upper = 8.0f;

  PowerCurveTable(double gamma, double offset) : m_Gamma(gamma), m_Offset(offset)
  {
    // The last steps' roundings grow with gamma (the linear term reaches gamma / 9 of f): up to
    // 4.5 they stay below 0.45 ulp (measured), beyond 5.5 the sum passes one ulp.
    m_Accurate = std::isfinite(gamma) && gamma > 0.0 && gamma <= 4.5 && std::isfinite(offset) && offset >= 0.0;
    for (unsigned int i = 0; i < Intervals; ++i)
    {
      // Interval i: exponent bits (i >> 2) + 8 k, mantissa quarter i & 3; the binades of
      // [2^-5, 8) have biased exponents 122..129, whose low three bits are (i >> 2).
      const unsigned int low3 = i >> 2;
      const int biased = 120 + static_cast<int>(low3) + (low3 < 2 ? 8 : 0);
      const double binade = std::ldexp(1.0, biased - 127);
      const double start = binade * (1.0 + 0.25 * double(i & 3u));
      const double c = start + binade * 0.125; // exact in float: CenterBits of every v of the interval
      // f(c + d) = A (1 + d / (c + offset))^gamma, A = f(c): coefficient j is A binom(gamma, j) / (c + offset)^j.
      const double base = c + offset;
      const double a = std::pow(base / (1.0 + offset), gamma);
      double binom = 1.0, scale = 1.0;
      double coefficient[Degree + 1];
      for (unsigned int j = 0; j <= Degree; ++j)
      {
        coefficient[j] = a * binom * scale;
        binom *= (gamma - double(j)) / double(j + 1);
        scale /= base;
      }
      const float high = static_cast<float>(coefficient[0]);
      m_High[i] = high;
      m_Low[i] = static_cast<float>(coefficient[0] - double(high));
      const float slope = static_cast<float>(coefficient[1]);
      m_SlopeHigh[i] = slope;
      m_SlopeLow[i] = static_cast<float>(coefficient[1] - double(slope));
      for (unsigned int j = 2; j <= Degree; ++j)
      {
        m_Coefficient[j - 2][i] = static_cast<float>(coefficient[j]);
      }
      // The remainder's bound on this interval: sum over j > Degree of |binom(gamma, j)| t^j with
      // t = (half the interval) / (c + offset); binom continues from j = Degree + 1.
      const double t = binade * 0.125 / base;
      double remainder = 0.0, power = std::pow(t, double(Degree + 1));
      for (unsigned int j = Degree + 1; j < 80; ++j)
      {
        remainder += std::fabs(binom) * power;
        binom *= (gamma - double(j)) / double(j + 1);
        power *= t;
      }
      m_Accurate = m_Accurate && std::isfinite(a) && a > 0.0 && remainder < 0x1p-27;
    }
  }

  /** Whether Evaluate is within one ulp: gamma in (0, 4.5] and every interval's Taylor remainder
   * below 2^-27 of f. True for the sRGB curve and every gamma curve up to 4.5. */
  bool
  IsAccurate() const
  {
    return m_Accurate;
  }
  double
  GetGamma() const
  {
    return m_Gamma;
  }
  double
  GetOffset() const
  {
    return m_Offset;
  }

  /** f(v) for v in [Lower, Upper); for other v, finite or not, a value that callers select
   * around (never a fault: every float has an interval). */
  ITK_COLORVOLUME_ALWAYS_INLINE float
  Evaluate(float v) const
  {
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    const unsigned int i = (bits >> 21) & 31u;
    const uint32_t centerBits = CenterBits(bits);
    float c;
    std::memcpy(&c, &centerBits, sizeof(c));
    const float d = v - c;
    float q = m_Coefficient[Degree - 2][i];
    for (unsigned int j = Degree - 2; j > 0; --j)
    {
      q = std::fma(q, d, m_Coefficient[j - 1][i]);
    }
    const float u = std::fma(q, d, m_SlopeLow[i]);
    const float w = std::fma(u, d, m_Low[i]);
    return std::fma(m_SlopeHigh[i], d, w) + m_High[i];
  }

  /** The bits of the center of v's interval from v's \a bits: v's sign, exponent and first two
   * mantissa bits (the interval), then the third mantissa bit set (the middle of the quarter
   * binade). For v in [Lower, Upper) it is the center the coefficients were expanded about; for
   * other v a float that callers select around. */
  static constexpr uint32_t CenterMask = 0xffe00000u;
  static constexpr uint32_t CenterBit = 0x00100000u;
  static ITK_COLORVOLUME_ALWAYS_INLINE uint32_t
  CenterBits(uint32_t bits)
  {
    return (bits & CenterMask) | CenterBit;
  }

#if ITK_COLORVOLUME_DISPATCH
  /** The table's columns in registers, two per column, for EvaluateAVX512. */
  struct Registers
  {
    __m512 high[2], low[2], slopeHigh[2], slopeLow[2], coefficient[Degree - 1][2];
  };

  ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
  Load(Registers & r) const
  {
    LoadPair(r.high, m_High);
    LoadPair(r.low, m_Low);
    LoadPair(r.slopeHigh, m_SlopeHigh);
    LoadPair(r.slopeLow, m_SlopeLow);
    for (unsigned int j = 0; j + 1 < Degree; ++j)
    {
      LoadPair(r.coefficient[j], m_Coefficient[j]);
    }
  }

  /** Evaluate on \a W vectors of 16 lanes \a v into \a f: the same operations in the same order,
   * hence the same bits. Each step is written for the W vectors in turn: the chain of seven
   * multiply-adds is long, and independent vectors side by side keep the scheduler fed. */
  template <int W>
  static ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
  EvaluateAVX512(const Registers & r, const __m512 * v, __m512 * f)
  {
    __m512i i[W];
    __m512 d[W], q[W];
    for (int w = 0; w < W; ++w)
    {
      // vpermt2ps reads the index's low five bits: bits 21-25 of v.
      const __m512i bits = _mm512_castps_si512(v[w]);
      i[w] = _mm512_srli_epi32(bits, 21);
      // CenterBits by one ternary-logic operation: (bits & CenterMask) | CenterBit (truth table 0xea).
      const __m512 c = _mm512_castsi512_ps(
        _mm512_ternarylogic_epi32(bits, _mm512_set1_epi32(int(CenterMask)), _mm512_set1_epi32(int(CenterBit)), 0xea));
      d[w] = _mm512_sub_ps(v[w], c);
      q[w] = Lookup(r.coefficient[Degree - 2], i[w]);
    }
    for (unsigned int j = Degree - 2; j > 0; --j)
    {
      for (int w = 0; w < W; ++w)
      {
        q[w] = _mm512_fmadd_ps(q[w], d[w], Lookup(r.coefficient[j - 1], i[w]));
      }
    }
    for (int w = 0; w < W; ++w)
    {
      q[w] = _mm512_fmadd_ps(q[w], d[w], Lookup(r.slopeLow, i[w]));
    }
    for (int w = 0; w < W; ++w)
    {
      q[w] = _mm512_fmadd_ps(q[w], d[w], Lookup(r.low, i[w]));
    }
    for (int w = 0; w < W; ++w)
    {
      f[w] = _mm512_add_ps(_mm512_fmadd_ps(Lookup(r.slopeHigh, i[w]), d[w], q[w]), Lookup(r.high, i[w]));
    }
  }

private:
  static ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
  LoadPair(__m512 * pair, const float * column)
  {
    pair[0] = _mm512_loadu_ps(column);
    pair[1] = _mm512_loadu_ps(column + 16);
  }
  static ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE __m512
  Lookup(const __m512 * pair, __m512i index)
  {
    return _mm512_permutex2var_ps(pair[0], index, pair[1]);
  }
#endif

private:
  double m_Gamma;
  double m_Offset;
  bool m_Accurate{ false };
  alignas(64) float m_High[Intervals]{};
  alignas(64) float m_Low[Intervals]{};
  alignas(64) float m_SlopeHigh[Intervals]{};
  alignas(64) float m_SlopeLow[Intervals]{};
  alignas(64) float m_Coefficient[Degree - 1][Intervals]{};
};
} // end namespace ColorVolumeMath
} // end namespace itk

#endif
