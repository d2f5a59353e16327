/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkOpacityTransferPower_h
#define itkOpacityTransferPower_h

#include "itkColorVolumeFastMath.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace itk
{
namespace ColorVolumeMath
{
/** \class OpacityTransferPower
 * \brief eq. 13's power, (alpha * scale)^exponent rounded to float, for a line of float alpha on
 * 16 lanes of AVX-512: the same floats as FastPow in double rounded to float, from tables
 * instead of a logarithm and an exponential.
 *
 * For alpha = 2^(E - 127) m (E its biased float exponent, m in [1, 2)) the power is
 * P1[E mod 16] P2[E div 16] C[j] (1 + r)^exponent: P1 and P2 the powers of the binades (16 x 16:
 * every normal float), j the top four bits of m, C[j] = (1 / invc[j])^exponent and
 * r = m invc[j] - 1, exact in double (|r| <= 2^-5), and (1 + r)^exponent by its binomial series
 * to r^5. Each table entry is computed once in long double and is within half an ulp of its
 * double; the series' remainder is bounded at construction from the exponent's binomial
 * coefficients, relative to (1 - max |r|)^exponent. That relative error, with the roundings and
 * FastPow's own bound of 1e-13, is the Window of a rounding test: a value farther than the window
 * from every midpoint between two floats rounds to the same float as the exact power and as
 * FastPow; a value within it (about one in 4,500 for exponent 1.5), a result in float's
 * subnormals or at its smallest normal, or a subnormal or infinite alpha is recomputed by FastPow
 * after the line's vector loop. Every positive alpha takes the tables and the clamp to 1 (from
 * alpha * scale >= 1 on, the tables' power is 1 or more, or within rounding of 1); zero, negative
 * and NaN alphas give 0. So the line is bit-identical to OpacityTransfer::Power on every lane. The
 * 16 lanes go as eight even and eight odd ones, each 64-bit lane holding an even lane's float in
 * its low half and an odd one's in its high half: shifts give the table indices and m as a double
 * without a conversion. Per eight values: four permutes, nine multiplies or multiply-adds, five
 * shifts and logic operations, against FastPow's ~40 operations and a division.
 *
 * Usable for scale in [2^-900, 2^900] and an exponent != 1 whose window is at most 2^-32 (the
 * series converges fast enough: every exponent up to about 4.5, for instance); otherwise callers
 * keep FastPow's loop.
 * \ingroup ColorVolume
 */
class OpacityTransferPower
{
public:
  OpacityTransferPower() = default;

  OpacityTransferPower(double scale, double exponent)
  {
    m_Usable = std::isfinite(scale) && scale >= 0x1p-900 && scale <= 0x1p900 && std::isfinite(exponent) &&
               exponent > 0.0 && exponent != 1.0 && exponent <= 60.0;
    if (!m_Usable)
    {
      return;
    }
    const long double e = exponent;
    // The binades: alpha = 2^(E - 127) m with E its biased float exponent, 1 to 254 (subnormal
    // alphas are rejected), E = 16 g + l: P1[l] = 2^(exponent l), P2[g] = (scale 2^(16 g - 127))^exponent.
    for (int l = 0; l < 16; ++l)
    {
      m_P1[l] = static_cast<double>(std::exp2(e * l));
    }
    for (int g = 0; g < 16; ++g)
    {
      m_P2[g] = static_cast<double>(std::pow(std::ldexp(static_cast<long double>(scale), 16 * g - 127), e));
    }
    // The intervals of m and the series of (1 + r)^exponent.
    double rMax = 0.0;
    for (int j = 0; j < 16; ++j)
    {
      const double c = 1.0 + (j + 0.5) / 16.0;
      const double invc = static_cast<double>(static_cast<float>(1.0 / c)); // 24 bits: m invc is exact
      m_InvC[j] = invc;
      m_C[j] = static_cast<double>(std::pow(1.0L / static_cast<long double>(invc), e));
      rMax = std::fmax(
        rMax, std::fmax(std::fabs((1.0 + j / 16.0) * invc - 1.0), std::fabs((1.0 + (j + 1) / 16.0) * invc - 1.0)));
    }
    long double binom = 1.0L;
    for (int k = 1; k <= 5; ++k)
    {
      binom *= (e - (k - 1)) / k;
      m_Series[k - 1] = static_cast<double>(binom);
    }
    long double remainder = 0.0L, power = std::pow(static_cast<long double>(rMax), 5.0L);
    for (int k = 6; k < 400; ++k)
    {
      binom *= (e - (k - 1)) / k;
      power *= rMax;
      remainder += std::fabs(binom) * power;
    }
    // Roundings: the tables (4 halves of an ulp), the series (about 3 ulps at its scale) and the
    // three products: below 2^-49 together; FastPow's bound 1e-13 (the float it gives is the one
    // nearest its own value).
    // The remainder relative to (1 + r)^exponent, which is at least (1 - rMax)^exponent.
    remainder /= std::pow(1.0L - static_cast<long double>(rMax), e);
    m_Window = static_cast<double>(remainder) + 0x1p-48 + 1.0e-13;
    m_Usable = std::isfinite(m_Window) && m_Window <= 0x1p-32;
    m_WindowUnits = static_cast<uint64_t>(std::ceil(m_Window * 0x1p53)) + 1;
  }

  bool
  IsUsable() const
  {
    return m_Usable;
  }
  /** The bound on the relative distance between the tables' value and both the exact power and
   * FastPow's: the rounding test's window. */
  double
  GetWindow() const
  {
    return m_Window;
  }

  /** The tables' value of the power for an \a x in (0, t) (t the smallest float whose scaled
   * value reaches 1) in double, as the vector lanes compute it (the same operations, each
   * correctly rounded), and in \a rejected whether the rounding test rejects it. */
  double
  Evaluate(float x, bool & rejected) const
  {
    uint32_t b;
    std::memcpy(&b, &x, sizeof(b));
    const unsigned int binade = (b >> 23) & 15u, group = (b >> 27) & 15u, interval = (b >> 19) & 15u;
    const uint64_t mBits = (static_cast<uint64_t>(b & 0x007fffffu) << 29) | 0x3ff0000000000000ULL;
    double m;
    std::memcpy(&m, &mBits, sizeof(m));
    const double r = std::fma(m, m_InvC[interval], -1.0);
    double q = std::fma(m_Series[4], r, m_Series[3]);
    q = std::fma(q, r, m_Series[2]);
    q = std::fma(q, r, m_Series[1]);
    q = std::fma(q, r, m_Series[0]);
    q = std::fma(q, r, 1.0);
    const double power = (m_P1[binade] * m_P2[group]) * (m_C[interval] * q);
    uint64_t p;
    std::memcpy(&p, &power, sizeof(p));
    const uint32_t distance = (static_cast<uint32_t>(p) + static_cast<uint32_t>(m_WindowUnits - (uint64_t(1) << 28))) &
                              ((uint32_t(1) << 29) - 1);
    rejected = distance <= 2 * m_WindowUnits || !(static_cast<float>(power) > 0x1p-126f) || x < 0x1p-126f;
    return power;
  }

#if ITK_COLORVOLUME_DISPATCH
  /** out[i] = clamp((in[i] * scale)^exponent, 0, 1) for i < n, as OpacityTransfer::Power with the
   * same scale and exponent (\a scalar, which the lanes the rounding test rejects call): every
   * value the same float. \a in may be \a out. Only on the AVX-512 level, where IsUsable(). */
  template <typename TScalar>
  ITK_COLORVOLUME_TARGET_AVX512 void
  Run(const float * in, float * out, size_t n, TScalar scalar) const
  {
    // Chunks of at most Chunk values, whose rejected lanes are recomputed after the chunk's
    // vector loop, so that the loop holds no call (every vector register is caller-saved: a
    // call in it would keep the tables in memory). In place, a chunk's rejected inputs are
    // kept before their outputs overwrite them.
    alignas(64) float values[Chunk];
    alignas(64) uint32_t where[Chunk];
    for (size_t start = 0; start < n; start += Chunk)
    {
      const size_t count = n - start < Chunk ? n - start : Chunk;
      const unsigned int rejected = RunChunk(in + start, out + start, count, values, where);
      for (unsigned int k = 0; k < rejected; ++k)
      {
        out[start + where[k]] = scalar(values[k]);
      }
    }
  }

private:
  static constexpr size_t Chunk = 512;

  struct Tables
  {
    __m512d p1[2], p2[2], invc[2], c[2], series[5];
    __m512i offset, span;
  };

  ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
  Load(Tables & t) const
  {
    for (int h = 0; h < 2; ++h)
    {
      t.p1[h] = _mm512_loadu_pd(m_P1 + 8 * h);
      t.p2[h] = _mm512_loadu_pd(m_P2 + 8 * h);
      t.invc[h] = _mm512_loadu_pd(m_InvC + 8 * h);
      t.c[h] = _mm512_loadu_pd(m_C + 8 * h);
    }
    for (int k = 0; k < 5; ++k)
    {
      t.series[k] = _mm512_set1_pd(m_Series[k]);
    }
    t.offset = _mm512_set1_epi32(static_cast<int>(static_cast<uint32_t>(m_WindowUnits - (uint64_t(1) << 28))));
    t.span = _mm512_set1_epi32(static_cast<int>(2 * m_WindowUnits));
  }

  /** Evaluate on the even (\a VOdd false) or odd lanes of 16 floats' bits \a w: each 64-bit lane
   * holds an even lane's bits in its low half and an odd lane's in its high half, so that shifts
   * of the 64-bit lanes give the indices (vpermt2pd reads the index's low four bits: E mod 16,
   * E div 16, m's top four bits) and m as a double without a conversion. */
  template <bool VOdd>
  ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE __m512d
  HalfPower(const Tables & t, __m512i w) const
  {
    constexpr unsigned int shift = VOdd ? 32 : 0;
    const __m512i binade = _mm512_srli_epi64(w, 23 + shift);
    const __m512i group = _mm512_srli_epi64(w, 27 + shift);
    const __m512i interval = _mm512_srli_epi64(w, 19 + shift);
    // m = (mantissa << 29) | bits of 1.0: (A & B) | C is the ternary function 0xEA.
    const __m512i mantissa = VOdd ? _mm512_srli_epi64(w, 3) : _mm512_slli_epi64(w, 29);
    const __m512d m = _mm512_castsi512_pd(_mm512_ternarylogic_epi64(
      mantissa, _mm512_set1_epi64(0x000fffffe0000000LL), _mm512_set1_epi64(0x3ff0000000000000LL), 0xEA));
    const __m512d one = _mm512_set1_pd(1.0);
    const __m512d r = _mm512_fmsub_pd(m, _mm512_permutex2var_pd(t.invc[0], interval, t.invc[1]), one);
    __m512d q = _mm512_fmadd_pd(t.series[4], r, t.series[3]);
    q = _mm512_fmadd_pd(q, r, t.series[2]);
    q = _mm512_fmadd_pd(q, r, t.series[1]);
    q = _mm512_fmadd_pd(q, r, t.series[0]);
    q = _mm512_fmadd_pd(q, r, one);
    const __m512d scaleOfBinade =
      _mm512_mul_pd(_mm512_permutex2var_pd(t.p1[0], binade, t.p1[1]), _mm512_permutex2var_pd(t.p2[0], group, t.p2[1]));
    return _mm512_mul_pd(scaleOfBinade, _mm512_mul_pd(_mm512_permutex2var_pd(t.c[0], interval, t.c[1]), q));
  }

  /** 16 values at \a i of the chunk, of which \a lanes are stored; the rejected ones appended to
   * \a values and \a where. */
  ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
  Block(const Tables & t,
        size_t i,
        __m512 x,
        float * out,
        __mmask16 lanes,
        float * values,
        uint32_t * where,
        unsigned int & rejected) const
  {
    // Every positive alpha takes the tables: from t on (alpha * scale >= 1) their power is at
    // least 1 (or within rounding of it; +Inf where the binade's power overflows), which the
    // clamp to 1 makes 1. Zero, negative and NaN alphas give 0.
    const __mmask16 positive = _mm512_cmp_ps_mask(x, _mm512_setzero_ps(), _CMP_GT_OQ);
    const __m512i w = _mm512_castps_si512(x);
    const __m512d even = HalfPower<false>(t, w);
    const __m512d odd = HalfPower<true>(t, w);
    // The lanes in order again: the rounded floats, and the low 32 bits of the doubles.
    const __m512i order = _mm512_setr_epi32(0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);
    const __m512 power = _mm512_permutex2var_ps(
      _mm512_castps256_ps512(_mm512_cvtpd_ps(even)), order, _mm512_castps256_ps512(_mm512_cvtpd_ps(odd)));
    const __m512 y = _mm512_maskz_min_ps(positive, power, _mm512_set1_ps(1.0f));
    if (lanes == 0xffff)
    {
      _mm512_storeu_ps(out, y);
    }
    else
    {
      _mm512_mask_storeu_ps(out, lanes, y);
    }
    // The rounding test: the float rounding point is bit 29 of the double, a midpoint where its
    // low 29 bits are 2^28; a power within the window's units of one is rejected. (Valid for a
    // power in float's normal range, checked below on the rounded value; a power at or above 1
    // rounds to 1, as the exact power, below 1 by less than the window, does.)
    const __m512i lowHalves =
      _mm512_permutex2var_epi32(_mm512_castpd_si512(even),
                                _mm512_setr_epi32(0, 16, 2, 18, 4, 20, 6, 22, 8, 24, 10, 26, 12, 28, 14, 30),
                                _mm512_castpd_si512(odd));
    const __m512i distance = _mm512_and_si512(_mm512_add_epi32(lowHalves, t.offset), _mm512_set1_epi32((1 << 29) - 1));
    const __mmask16 tie = _mm512_mask_cmple_epu32_mask(positive, distance, t.span);
    // Also rejected: rounded to float's subnormals or to its smallest normal (whose double may
    // lie in the binade below), or a subnormal or infinite alpha (vfpclassps: denormal 0x20,
    // +Inf 0x08), whose bits are not 2^(E - 127) m.
    const __mmask16 again =
      _mm512_kor(_mm512_kor(tie, _mm512_mask_cmp_ps_mask(positive, power, _mm512_set1_ps(0x1p-126f), _CMP_LE_OQ)),
                 _mm512_mask_fpclass_ps_mask(positive, x, 0x28));
    if (again != 0)
    {
      const __m512i lanes16 = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
      _mm512_mask_compressstoreu_ps(values + rejected, again, x);
      _mm512_mask_compressstoreu_epi32(
        where + rejected, again, _mm512_add_epi32(lanes16, _mm512_set1_epi32(static_cast<int>(i))));
      rejected += static_cast<unsigned int>(__builtin_popcount(again));
    }
  }

  /** One chunk of \a n <= Chunk values; returns the number of rejected lanes, whose inputs and
   * positions it has put in \a values and \a where. */
  ITK_COLORVOLUME_TARGET_AVX512 unsigned int
  RunChunk(const float * in, float * out, size_t n, float * values, uint32_t * where) const
  {
    Tables t;
    Load(t);
    unsigned int rejected = 0;
    size_t i = 0;
    for (; i + 16 <= n; i += 16)
    {
      Block(t, i, _mm512_loadu_ps(in + i), out + i, __mmask16(0xffff), values, where, rejected);
    }
    if (i < n)
    {
      const __mmask16 lanes = static_cast<__mmask16>((1u << (n - i)) - 1u);
      Block(t, i, _mm512_maskz_loadu_ps(lanes, in + i), out + i, lanes, values, where, rejected);
    }
    return rejected;
  }
#endif

private:
  double m_P1[16]{};
  double m_P2[16]{};
  double m_InvC[16]{};
  double m_C[16]{};
  double m_Series[5]{};
  double m_Window{ 1.0 };
  uint64_t m_WindowUnits{ 0 };
  bool m_Usable{ false };
};
} // end namespace ColorVolumeMath
} // end namespace itk

#endif
