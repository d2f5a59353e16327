/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRGBToLuvImageFilter_h
#define itkRGBToLuvImageFilter_h

#include "itkImageToImageFilter.h"
#include "itkColorProfile.h"
#include "itkColorVolumeMath.h"
#include "itkPixelTraits.h"

#include <memory>
#include <type_traits>
#if ITK_COLORVOLUME_DISPATCH
#  include <immintrin.h>
#endif
#include <vector>

namespace itk
{
namespace Functor
{
/** \class RGBToLuv
 * \brief Converts RGB pixels to CIE L*u*v* (CIE 1976), for one pixel or a contiguous run.
 *
 * Holds a ColorProfile and what is precomputed from it: the transfer-curve table for 8- and
 * 16-bit input, and the four rows that map linear RGB straight to
 * t = Y/Yn, d = X + 15Y + 3Z, nu = 4X - u'n d and nv = 9Y - v'n d. Then
 *
 *   L* = 116 cbrt(t) - 16 if t > epsilon, else kappa t   (epsilon = 216/24389, kappa = 24389/27)
 *   u* = 13 L* (u' - u'n) = 13 L* nu / d,   v* = 13 L* nv / d
 *
 * Writing u' - u'n as nu/d (one dot product) avoids the cancellation of 4X/d - u'n, so white
 * maps to u* = v* = 0 to rounding. Computation is in the output's component type (float or
 * double); the cube root is ColorVolumeMath::FastCbrt (measured against std::cbrt in
 * Testing/Benchmarks); the multiply-adds are fused (std::fma) on every level. For integer input
 * under a profile that keeps d > 0 for every color but black (IsBounded(): every built-in
 * profile) u* and v* are 13 nu (L* / d) and 13 nv (L* / d), without the saturation below, which
 * cannot act there, and for 8-bit input and float output on AVX-512 the cube root is
 * ColorVolumeMath::FastCbrtUnit (a table's first guess: one permute in the kernels, a slow
 * gather in compiled loops). 8-bit input with float output has hand-vectorised AVX-512 kernels
 * (ConvertEightBitAVX512, ConvertEightBitVBMI) for such profiles, with the same operations in the
 * same order as the portable loop on that level, hence the same bits. So every level gives the
 * same bits, except that this bounded float path on AVX-512 differs from the lower levels by its
 * cube root (both under one ulp from the exact one; every level's accuracy is tested).
 *
 * Numerical policy:
 * - Integer input is normalised by its type's maximum (255, 65535) through a table.
 * - Float input is used as given, without clamping: below 0 the transfer curve's linear segment
 *   is extended (ColorProfileEnums::Transfer). Only magnitudes beyond +-2^20, far outside any
 *   image and where intermediate results would overflow, saturate at +-2^20; NaN components are
 *   read as 0.
 * - d = X + 15Y + 3Z = 0 (black) gives u* = v* = 0, and black gives (0, 0, 0).
 * - For out-of-gamut input whose d nearly cancels, u' - u'n and v' - v'n saturate at +-1e4.
 * - Hence no NaN or Inf for any input.
 *
 * \ingroup ColorVolume
 */
template <typename TInput, typename TOutput>
class RGBToLuv
{
public:
  using InputComponentType = typename PixelTraits<TInput>::ValueType;
  using OutputComponentType = typename PixelTraits<TOutput>::ValueType;
  using RealType = OutputComponentType;

  static_assert(PixelTraits<TInput>::Dimension == 3, "RGBToLuv needs a 3-component input pixel");
  static_assert(PixelTraits<TOutput>::Dimension == 3, "RGBToLuv needs a 3-component output pixel");
  static_assert(std::is_floating_point<OutputComponentType>::value, "RGBToLuv output components are float or double");
  static_assert(sizeof(TOutput) == 3 * sizeof(OutputComponentType), "output pixel must be 3 packed components");
  static_assert(std::is_floating_point<InputComponentType>::value ||
                  (std::is_integral<InputComponentType>::value && std::is_unsigned<InputComponentType>::value &&
                   sizeof(InputComponentType) <= 2),
                "RGBToLuv input components are unsigned char, unsigned short, float or double");

  static constexpr bool InputIsInteger = std::is_integral<InputComponentType>::value;
  /** Magnitude at which float input saturates. */
  static constexpr double InputSaturation = 1048576.0;
  /** Magnitude at which u' - u'n and v' - v'n saturate. */
  static constexpr double ChromaticitySaturation = 1.0e4;

  RGBToLuv() { this->SetProfile(ColorProfile::SRGB()); }

  /** Sets the profile and rebuilds the precomputed rows and tables. */
  void
  SetProfile(const ColorProfile & profile)
  {
    m_Profile = profile;
    const ColorProfile::MatrixType & m = profile.GetRGBToXYZMatrix();
    const double yn = profile.GetWhiteXYZ()[1];
    const double un = profile.GetWhiteUPrime();
    const double vn = profile.GetWhiteVPrime();
    for (unsigned int c = 0; c < 3; ++c)
    {
      const double dc = m(0, c) + 15.0 * m(1, c) + 3.0 * m(2, c);
      m_T[c] = static_cast<RealType>(m(1, c) / yn);
      m_D[c] = static_cast<RealType>(dc);
      m_NU[c] = static_cast<RealType>(13.0 * (4.0 * m(0, c) - un * dc));
      m_NV[c] = static_cast<RealType>(13.0 * (9.0 * m(1, c) - vn * dc));
    }
    m_Bounded = false;
    if constexpr (InputIsInteger)
    {
      constexpr size_t maxValue = std::numeric_limits<InputComponentType>::max();
      auto table = std::make_shared<std::vector<RealType>>(maxValue + 1);
      for (size_t i = 0; i <= maxValue; ++i)
      {
        (*table)[i] = static_cast<RealType>(profile.ToLinear(static_cast<double>(i) / static_cast<double>(maxValue)));
      }
      m_Table = table;
      // Bounded (see LinearToLuv): the table's values are finite and >= 0, every d row is > 0
      // and |13 nu|, |13 nv| rows are at most 13 * 1000 d rows. Then d = 0 only for black and
      // |u' - u'n|, |v' - v'n| <= 1000 < ChromaticitySaturation for every integer input.
      bool bounded = true;
      RealType tableMax = 0;
      for (RealType value : *table)
      {
        bounded = bounded && std::isfinite(value) && value >= RealType(0);
        tableMax = std::max(tableMax, value);
      }
      // And t below 2 for every color (ColorVolumeMath::FastCbrtUnit's range; white gives 1).
      RealType tMax = 0;
      for (unsigned int c = 0; c < 3; ++c)
      {
        tMax += std::max(m_T[c], RealType(0)) * tableMax;
      }
      bounded = bounded && tMax <= RealType(1.99);
      for (unsigned int c = 0; c < 3; ++c)
      {
        const RealType limit = RealType(13000) * m_D[c];
        bounded = bounded && m_D[c] > RealType(0) && std::isfinite(limit) && std::abs(m_NU[c]) <= limit &&
                  std::abs(m_NV[c]) <= limit;
      }
      m_Bounded = bounded;
      if constexpr (HasEightBitAVX512Kernel)
      {
        // For ConvertEightBitAVX512: the table's floats split into their high and low 16 bits.
        auto halves = std::make_shared<EightBitTableHalves>();
        for (size_t i = 0; i < 256; ++i)
        {
          uint32_t bits;
          std::memcpy(&bits, table->data() + i, sizeof(bits));
          halves->high[i] = static_cast<uint16_t>(bits >> 16);
          halves->low[i] = static_cast<uint16_t>(bits & 0xffffu);
          for (unsigned int k = 0; k < 4; ++k)
          {
            halves->planes[k][i] = static_cast<uint8_t>(bits >> (8 * k));
          }
        }
        m_TableHalves = halves;
      }
    }
  }

  const ColorProfile &
  GetProfile() const
  {
    return m_Profile;
  }

  /** Whether Convert's AVX-512 kernels write with streaming stores, which write whole 64-byte
   * lines without reading them from memory first (one line in 16 still with normal stores, see
   * ConvertEightBitVBMI): for an output larger than the caches. RGBToLuvImageFilter sets it for
   * each update (ColorVolumeDetail::StreamingStoreBytes); a small output is better stored
   * normally, to stay in the cache for the next filter. The values are the same either way.
   * Default off. */
  void
  SetStreamingStores(bool streaming)
  {
    m_StreamingStores = streaming;
  }
  bool
  GetStreamingStores() const
  {
    return m_StreamingStores;
  }

  /** Whether the profile and input type allow the bounded formulas (see LinearToLuv) and so the
   * AVX-512 kernels: 8/16-bit input and a profile whose rows keep d > 0 for every color but black
   * (every built-in profile). Other profiles take the general path, with saturation. */
  bool
  IsBounded() const
  {
    return m_Bounded;
  }

  bool
  operator==(const RGBToLuv & other) const
  {
    return m_Profile == other.m_Profile;
  }
  bool
  operator!=(const RGBToLuv & other) const
  {
    return !(*this == other);
  }

  /** Linear light of one encoded component (table for integer input). */
  ITK_COLORVOLUME_ALWAYS_INLINE RealType
  Linearize(InputComponentType c) const
  {
    if constexpr (InputIsInteger)
    {
      return (*m_Table)[c];
    }
    else
    {
      double v = static_cast<double>(c);
      v = (v == v) ? v : 0.0; // NaN reads as 0
      v = std::min(std::max(v, -InputSaturation), InputSaturation);
      return static_cast<RealType>(m_Profile.ToLinear(v));
    }
  }

  /** One pixel. */
  inline TOutput
  operator()(const TInput & in) const
  {
    RealType r[1] = { Linearize(in[0]) };
    RealType g[1] = { Linearize(in[1]) };
    RealType b[1] = { Linearize(in[2]) };
    RealType L[1], u[1], v[1];
    this->LinearToLuvOf(r, g, b, L, u, v, 1);
    TOutput out;
    out[0] = L[0];
    out[1] = u[0];
    out[2] = v[0];
    return out;
  }

  /** A contiguous run of \a n pixels, compiled for the CPU's best instruction set
   * (ColorVolumeMath::GetInstructionSet: the baseline, AVX2 + FMA or AVX-512). */
  void
  Convert(const TInput * in, TOutput * out, size_t n) const
  {
#if ITK_COLORVOLUME_DISPATCH
    if constexpr (HasEightBitAVX512Kernel)
    {
      if (m_Bounded && n >= 32 && ColorVolumeMath::GetInstructionSet() == ColorVolumeMath::InstructionSet::AVX512)
      {
        bool stream = false;
        if (m_StreamingStores && n >= 256)
        {
          // The kernels stream whole 64-byte lines (16 pixels are 3 lines): the first pixels, up
          // to 15, go to the portable loop so that the kernel starts at a line (a float's address
          // is a multiple of 4, and 12 k mod 64 takes every such value for k < 16).
          size_t head = 0;
          while (head < 16 && (reinterpret_cast<uintptr_t>(out + head) & 63) != 0)
          {
            ++head;
          }
          stream = head < 16;
          if (stream && head > 0)
          {
            ColorVolumeMath::Dispatch<ConvertKernel>(this, in, out, head);
            in += head;
            out += head;
            n -= head;
          }
        }
        size_t done;
        if (ColorVolumeMath::UseAVX512VBMI())
        {
          done = stream ? this->ConvertEightBitVBMI<true>(in, out, n) : this->ConvertEightBitVBMI<false>(in, out, n);
        }
        else
        {
          done =
            stream ? this->ConvertEightBitAVX512<true>(in, out, n) : this->ConvertEightBitAVX512<false>(in, out, n);
        }
        in += done;
        out += done;
        n -= done;
      }
    }
#endif
    if (n > 0)
    {
      ColorVolumeMath::Dispatch<ConvertKernel>(this, in, out, n);
    }
  }

  /** Whether Convert has a hand-vectorised AVX-512 kernel for this pixel pair (8-bit in, float out). */
  static constexpr bool HasEightBitAVX512Kernel =
    std::is_same<InputComponentType, unsigned char>::value && std::is_same<RealType, float>::value;

  /** ConvertBlocks for ColorVolumeMath::Dispatch. */
  struct ConvertKernel
  {
    static ITK_COLORVOLUME_ALWAYS_INLINE void
    Run(const RGBToLuv * self, const TInput * in, TOutput * out, size_t n)
    {
      self->ConvertBlocks(in, out, n);
    }
  };

  /** The kernel, in blocks: the transfer curve into three planar arrays (a table gather for
   * integer input), the conversion as a plain planar loop that vectorises on every level (on the
   * SSE2 baseline too; there interleaved stores of 3 would need SSSE3 shuffles), then the
   * interleaving into the output pixels. */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  ConvertBlocks(const TInput * in, TOutput * out, size_t n) const
  {
    constexpr size_t Block = 256;
    alignas(64) RealType r[Block];
    alignas(64) RealType g[Block];
    alignas(64) RealType b[Block];
    alignas(64) RealType L[Block];
    alignas(64) RealType u[Block];
    alignas(64) RealType v[Block];
    RealType * o = reinterpret_cast<RealType *>(out);
    for (size_t start = 0; start < n; start += Block)
    {
      const size_t m = std::min(Block, n - start);
      const TInput * p = in + start;
      if constexpr (InputIsInteger)
      {
        const RealType * table = m_Table->data();
        for (size_t i = 0; i < m; ++i)
        {
          r[i] = table[p[i][0]];
          g[i] = table[p[i][1]];
          b[i] = table[p[i][2]];
        }
      }
      else
      {
        for (size_t i = 0; i < m; ++i)
        {
          r[i] = Linearize(p[i][0]);
          g[i] = Linearize(p[i][1]);
          b[i] = Linearize(p[i][2]);
        }
      }
      this->LinearToLuvOf(r, g, b, L, u, v, m);
      RealType * q = o + 3 * start;
      for (size_t i = 0; i < m; ++i)
      {
        q[3 * i] = L[i];
        q[3 * i + 1] = u[i];
        q[3 * i + 2] = v[i];
      }
    }
  }

  /** LinearToLuv with this functor's path: bounded or not, and where the AVX-512 kernels run (8-bit
   * input, float output, the AVX-512 level) FastCbrtUnit, as in the kernels (whose table lookups
   * are one permute each). Everywhere else FastCbrt: the compiler's gathers for the table took
   * 2.2x the time on AVX2 and 2x for 16-bit input on AVX-512. The level is the one Dispatch runs
   * (GetInstructionSet), so a run's kernel, head and tail agree. */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  LinearToLuvOf(const RealType * r,
                const RealType * g,
                const RealType * b,
                RealType * L,
                RealType * u,
                RealType * v,
                size_t n) const
  {
    if (!m_Bounded)
    {
      LinearToLuv<false, false>(r, g, b, L, u, v, n);
    }
    else if (HasEightBitAVX512Kernel && ColorVolumeMath::GetInstructionSet() == ColorVolumeMath::InstructionSet::AVX512)
    {
      LinearToLuv<true, true>(r, g, b, L, u, v, n);
    }
    else
    {
      LinearToLuv<true, false>(r, g, b, L, u, v, n);
    }
  }

  /** Linear RGB -> L*u*v*, planar in and out. The rows give t, d and 13 nu, 13 nv (13 folded
   * into the rows). \a Bounded (m_Bounded: integer input through a table of values >= 0 and a
   * profile whose d rows are positive and whose chromaticity rows are at most 1000 times them):
   * then d = 0 only for black, u' - u'n and v' - v'n never come near ChromaticitySaturation, and
   * u* = 13 nu (L* / d), v* = 13 nv (L* / d), one division and two multiplies; and t < 2, so
   * that with \a UnitCbrt a float cube root is ColorVolumeMath::FastCbrtUnit (a table's first
   * guess, one step) instead of FastCbrt. Otherwise the quotients 13 nu / d, 13 nv / d saturate
   * at +-13 ChromaticitySaturation and are multiplied by L*. */
  template <bool Bounded, bool UnitCbrt>
  ITK_COLORVOLUME_ALWAYS_INLINE void
  LinearToLuv(const RealType * __restrict r,
              const RealType * __restrict g,
              const RealType * __restrict b,
              RealType * __restrict Lout,
              RealType * __restrict uout,
              RealType * __restrict vout,
              size_t n) const
  {
    constexpr RealType eps = static_cast<RealType>(ColorVolumeMath::CIEEpsilon);
    constexpr RealType kappa = static_cast<RealType>(ColorVolumeMath::CIEKappa);
    constexpr RealType qmax = static_cast<RealType>(13.0 * ChromaticitySaturation);
    const RealType t0 = m_T[0], t1 = m_T[1], t2 = m_T[2];
    const RealType d0 = m_D[0], d1 = m_D[1], d2 = m_D[2];
    const RealType u0 = m_NU[0], u1 = m_NU[1], u2 = m_NU[2];
    const RealType v0 = m_NV[0], v1 = m_NV[1], v2 = m_NV[2];
    for (size_t i = 0; i < n; ++i)
    {
      const RealType R = r[i], G = g[i], B = b[i];
      // Fused multiply-adds (one instruction from AVX2 on, and the same bits on every level).
      const RealType t = std::fma(t2, B, std::fma(t1, G, t0 * R));
      const RealType d = std::fma(d2, B, std::fma(d1, G, d0 * R));
      const RealType nu = std::fma(u2, B, std::fma(u1, G, u0 * R));
      const RealType nv = std::fma(v2, B, std::fma(v1, G, v0 * R));
      // Plain selects on computed values. GCC if-converts (and so vectorises) this loop only
      // with -fno-trapping-math, which the ColorVolume target adds: IEEE results are unchanged.
      RealType c;
      if constexpr (Bounded && UnitCbrt && std::is_same<RealType, float>::value)
      {
        c = ColorVolumeMath::FastCbrtUnit(t > eps ? t : eps); // t < 2 here
      }
      else
      {
        c = ColorVolumeMath::FastCbrt(t > eps ? t : eps);
      }
      const RealType L = t > eps ? std::fma(RealType(116), c, RealType(-16)) : kappa * t;
      const bool zero = d == RealType(0);
      const RealType divisor = zero ? RealType(1) : d;
      if constexpr (Bounded)
      {
        const RealType s = zero ? RealType(0) : L / divisor;
        Lout[i] = L;
        uout[i] = nu * s;
        vout[i] = nv * s;
      }
      else
      {
        RealType qu, qv;
        if constexpr (InputIsInteger)
        {
          // One division: integer input gives d = 0 or |d| far above the denormals (a sum of
          // three table values times the rows' coefficients; the smallest non-zero value is about
          // 3e-11, a 16-bit code of 1 under gamma 2.2, and a cancellation leaves at least its
          // rounding, some 1e-18), so 1/d is finite.
          const RealType inverse = RealType(1) / divisor;
          qu = zero ? RealType(0) : nu * inverse;
          qv = zero ? RealType(0) : nv * inverse;
        }
        else
        {
          // Two divisions rather than a reciprocal: 1/d overflows for denormal d, nu/d does not.
          qu = zero ? RealType(0) : nu / divisor;
          qv = zero ? RealType(0) : nv / divisor;
        }
        qu = qu < -qmax ? -qmax : (qu > qmax ? qmax : qu);
        qv = qv < -qmax ? -qmax : (qv > qmax ? qmax : qv);
        Lout[i] = L;
        uout[i] = L * qu;
        vout[i] = L * qv;
      }
    }
  }

private:
#if ITK_COLORVOLUME_DISPATCH
  /** ColorVolumeMath::FastCbrtUnit on 16 lanes, its table in four registers (Constants16): the
   * same operations in the same order, hence the same bits. */
  static ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE __m512
  CbrtUnit16(const __m512 * tableA, const __m512 * tableB, __m512 x)
  {
    // vpermt2ps reads the index's low five bits: bits 21-25 of x.
    const __m512i i = _mm512_srli_epi32(_mm512_castps_si512(x), 21);
    const __m512 y = _mm512_fmadd_ps(
      _mm512_permutex2var_ps(tableB[0], i, tableB[1]), x, _mm512_permutex2var_ps(tableA[0], i, tableA[1]));
    const __m512 c0 = _mm512_mul_ps(_mm512_mul_ps(x, y), y);
    // fnmadd(a, b, c) = c - a b with one rounding: std::fma(-a, b, c).
    const __m512 e = _mm512_fnmadd_ps(c0, y, _mm512_set1_ps(1.0f));
    __m512 p = _mm512_fmadd_ps(e, _mm512_set1_ps(40.0f / 81.0f), _mm512_set1_ps(5.0f / 9.0f));
    p = _mm512_fmadd_ps(e, p, _mm512_set1_ps(2.0f / 3.0f));
    return _mm512_fmadd_ps(_mm512_mul_ps(c0, p), e, c0);
  }

  /** The constants of LuvOf16, kept in registers across the AVX-512 kernels' loops: the
   * broadcast matrix rows, the interleaving permutes (KernelIndices) and the cube root's table. */
  struct Constants16
  {
    __m512 t[3], d[3], nu[3], nv[3];
    __m512i fromLu[3], fromV[3];
    __mmask16 vLanes[3];
    __m512 cbrtA[2], cbrtB[2];
  };

  /** The table lookup of 32 lanes of 16-bit byte values (0..255), as the high and the low 16 bits
   * of the 256 floats, each half in eight registers of 32 words: vpermt2w picks among 64 entries
   * by the index's low six bits and two blends on bits 6 and 7 choose among the four results.
   * A 16-lane gather costs more (measured), and the lookup of whole floats (vpermt2ps, 32 entries
   * per instruction) twice as much. */
  static ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE __m512i
  LookupHalves(const __m512i * half, __m512i index, __mmask32 bit6, __mmask32 bit7)
  {
    const __m512i q0 = _mm512_mask_blend_epi16(
      bit6, _mm512_permutex2var_epi16(half[0], index, half[1]), _mm512_permutex2var_epi16(half[2], index, half[3]));
    const __m512i q1 = _mm512_mask_blend_epi16(
      bit6, _mm512_permutex2var_epi16(half[4], index, half[5]), _mm512_permutex2var_epi16(half[6], index, half[7]));
    return _mm512_mask_blend_epi16(bit7, q0, q1);
  }

  /** fma(row[2], b, fma(row[1], g, row[0] r)), as the portable loop evaluates it. */
  static ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE __m512
  Dot16(const __m512 * row, __m512 r, __m512 g, __m512 b)
  {
    return _mm512_fmadd_ps(row[2], b, _mm512_fmadd_ps(row[1], g, _mm512_mul_ps(row[0], r)));
  }

  /** LinearToLuv<true, true> of 16 pixels (m_Bounded: the kernels run only then), then their
   * interleaved store at \a q (48 floats; with streaming stores if \a stream, q then at a
   * 64-byte line). The cube root is taken of t itself: below epsilon (where the portable loop
   * takes it of epsilon) it is not used, and it is finite there. The masked division gives 0
   * for d = 0 as the portable select does. */
  static ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
  LuvOf16(const Constants16 & k, __m512 R, __m512 G, __m512 B, float * q, bool stream)
  {
    const __m512 t = Dot16(k.t, R, G, B);
    const __m512 d = Dot16(k.d, R, G, B);
    const __m512 nu = Dot16(k.nu, R, G, B);
    const __m512 nv = Dot16(k.nv, R, G, B);
    const __m512 c = CbrtUnit16(k.cbrtA, k.cbrtB, t);
    const __mmask16 above =
      _mm512_cmp_ps_mask(t, _mm512_set1_ps(static_cast<float>(ColorVolumeMath::CIEEpsilon)), _CMP_GT_OQ);
    const __m512 L =
      _mm512_mask_blend_ps(above,
                           _mm512_mul_ps(_mm512_set1_ps(static_cast<float>(ColorVolumeMath::CIEKappa)), t),
                           _mm512_fmsub_ps(_mm512_set1_ps(116.0f), c, _mm512_set1_ps(16.0f)));
    const __mmask16 nonzero = _mm512_cmp_ps_mask(d, _mm512_setzero_ps(), _CMP_NEQ_UQ);
    const __m512 s = _mm512_maskz_div_ps(nonzero, L, d);
    const __m512 u = _mm512_mul_ps(nu, s);
    const __m512 v = _mm512_mul_ps(nv, s);
    for (int j = 0; j < 3; ++j)
    {
      const __m512 lu = _mm512_permutex2var_ps(L, k.fromLu[j], u);
      const __m512 luv = _mm512_mask_permutexvar_ps(lu, k.vLanes[j], k.fromV[j], v);
      if (stream)
      {
        _mm512_stream_ps(q + 16 * j, luv);
      }
      else
      {
        _mm512_storeu_ps(q + 16 * j, luv);
      }
    }
  }

  /** The permute indices of ConvertEightBitAVX512, computed at compile time (the kernel is called
   * once per scanline: nothing is built per call but the broadcasts).
   * - word, shift: word lane w = 8 j + m (j: 128-bit lane, m < 8) carries pixel 4 j + m for m < 4
   *   and 16 + 4 j + m - 4 otherwise, which the unpacks (within 128-bit lanes) put in order.
   *   Channel c of pixel p is byte 3 p + c: word (3 p + c) / 2 of the 96 bytes, shifted by 8 if odd.
   * - fromLu, fromV, vLanes: output vector j, lane i holds component (16 j + i) mod 3 of pixel
   *   (16 j + i) / 3: L* or u* by one two-source permute (index bit 4 picks u*), then v* into its
   *   lanes by a masked one. */
  struct KernelIndices
  {
    alignas(64) uint16_t word[3][32]{};
    alignas(64) uint16_t shift[3][32]{};
    alignas(64) int32_t fromLu[3][16]{};
    alignas(64) int32_t fromV[3][16]{};
    uint32_t vLanes[3]{};
    constexpr KernelIndices()
    {
      for (int c = 0; c < 3; ++c)
      {
        for (int w = 0; w < 32; ++w)
        {
          const int j = w / 8, m = w % 8;
          const int pixel = m < 4 ? 4 * j + m : 16 + 4 * j + m - 4;
          word[c][w] = static_cast<uint16_t>((3 * pixel + c) / 2);
          shift[c][w] = static_cast<uint16_t>(8 * ((3 * pixel + c) % 2));
        }
        for (int i = 0; i < 16; ++i)
        {
          const int e = 16 * c + i, pixel = e / 3, component = e % 3;
          fromLu[c][i] = pixel + (component == 1 ? 16 : 0);
          fromV[c][i] = pixel;
          vLanes[c] |= (component == 2 ? 1u : 0u) << i;
        }
      }
    }
  };

  /** The constants of LuvOf16 for this functor's profile. */
  ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE Constants16
  MakeConstants16() const
  {
    static constexpr KernelIndices indices{};
    Constants16 k;
    for (int c = 0; c < 3; ++c)
    {
      k.t[c] = _mm512_set1_ps(m_T[c]);
      k.d[c] = _mm512_set1_ps(m_D[c]);
      k.nu[c] = _mm512_set1_ps(m_NU[c]);
      k.nv[c] = _mm512_set1_ps(m_NV[c]);
      k.fromLu[c] = _mm512_load_si512(indices.fromLu[c]);
      k.fromV[c] = _mm512_load_si512(indices.fromV[c]);
      k.vLanes[c] = static_cast<__mmask16>(indices.vLanes[c]);
    }
    for (int h = 0; h < 2; ++h)
    {
      k.cbrtA[h] = _mm512_load_ps(ColorVolumeMath::CbrtUnitTable::a + 16 * h);
      k.cbrtB[h] = _mm512_load_ps(ColorVolumeMath::CbrtUnitTable::b + 16 * h);
    }
    return k;
  }

  /** 8-bit RGB -> float L*u*v* on AVX-512, 32 pixels per step; returns how many pixels it
   * converted (a multiple of 32; Convert does the rest). Every operation is the portable loop's
   * (ConvertBlocks with LinearToLuv<true, true> on this level), in the same order, fused where
   * it uses std::fma, so the kernel and the portable loop give the same bits. What the compiler
   * made of the portable loop spent most of its time on the table lookups (lane by lane) and on
   * staging the planar arrays. Here each channel's 32 bytes are taken out of the 96 input bytes
   * as 16-bit words by one two-source word permute, a shift and a mask, looked up
   * (LookupHalves), and the halves joined into floats by two unpacks; the word lanes are ordered
   * so that the unpacks give pixels 0..15 and 16..31 in order. The results are interleaved by two
   * permutes per output vector. */
  template <bool Stream>
  ITK_COLORVOLUME_TARGET_AVX512 size_t
  ConvertEightBitAVX512(const TInput * in, TOutput * out, size_t n) const
  {
    const unsigned char * src = reinterpret_cast<const unsigned char *>(in);
    float * dst = reinterpret_cast<float *>(out);
    __m512i hi[8], lo[8];
    for (unsigned int r = 0; r < 8; ++r)
    {
      hi[r] = _mm512_load_si512(m_TableHalves->high + 32 * r);
      lo[r] = _mm512_load_si512(m_TableHalves->low + 32 * r);
    }
    static constexpr KernelIndices indices{};
    __m512i word[3], shift[3];
    for (int c = 0; c < 3; ++c)
    {
      word[c] = _mm512_load_si512(indices.word[c]);
      shift[c] = _mm512_load_si512(indices.shift[c]);
    }
    const Constants16 k = MakeConstants16();
    const __m512i byteMask = _mm512_set1_epi16(255);
    const size_t steps = n / 32;
    for (size_t step = 0; step < steps; ++step)
    {
      // 96 bytes of input: 64, then 32 by a masked load that reads no byte beyond them.
      const unsigned char * p = src + 96 * step;
      const __m512i first = _mm512_loadu_si512(p);
      const __m512i second = _mm512_maskz_loadu_epi32(0x00ff, p + 64);
      __m512 low[3], high[3];
      for (int c = 0; c < 3; ++c)
      {
        const __m512i code =
          _mm512_and_si512(_mm512_srlv_epi16(_mm512_permutex2var_epi16(first, word[c], second), shift[c]), byteMask);
        const __mmask32 bit6 = _mm512_test_epi16_mask(code, _mm512_set1_epi16(64));
        const __mmask32 bit7 = _mm512_test_epi16_mask(code, _mm512_set1_epi16(128));
        const __m512i h = LookupHalves(hi, code, bit6, bit7);
        const __m512i l = LookupHalves(lo, code, bit6, bit7);
        low[c] = _mm512_castsi512_ps(_mm512_unpacklo_epi16(l, h));
        high[c] = _mm512_castsi512_ps(_mm512_unpackhi_epi16(l, h));
      }
      float * q = dst + 96 * step;
      // Streaming: the first 16 pixels of every eighth step (one of every 16 lines) with normal
      // stores (see ConvertEightBitVBMI).
      LuvOf16(k, low[0], low[1], low[2], q, Stream && step % 8 != 0);
      LuvOf16(k, high[0], high[1], high[2], q + 48, Stream);
    }
    if constexpr (Stream)
    {
      _mm_sfence(); // the streaming stores are seen before the threads join
    }
    return 32 * steps;
  }

  /** The byte permutes of ConvertEightBitVBMI. The four byte planes of the looked-up floats are
   * joined by byte and then word unpacks, which work within 128-bit lanes: float vector k, lane
   * 4 j + i (j: 128-bit lane) comes from plane position 16 j + 4 k + i. So channel c's byte of
   * pixel 16 k + 4 j + i is put at that position, and the floats come out in pixel order. */
  struct VBMIIndices
  {
    alignas(64) uint8_t channel[3][64]{};
    constexpr VBMIIndices()
    {
      for (int c = 0; c < 3; ++c)
      {
        for (int position = 0; position < 64; ++position)
        {
          const int j = position / 16, k = (position % 16) / 4, i = position % 4;
          channel[c][position] = static_cast<uint8_t>(3 * (16 * k + 4 * j + i) + c);
        }
      }
    }
  };

  /** As ConvertEightBitAVX512 (the same arithmetic, LuvOf16, so the same bits), 64 pixels per
   * step, on CPUs with AVX-512 VBMI (byte permutes): each channel's 64 bytes come out of the 192
   * input bytes by a two-source byte permute, a one-source one and a blend; the table is looked up
   * as four byte planes of 256 entries (two two-source byte permutes of 128 entries and a blend on
   * the index's top bit each), and the planes joined into floats by four byte and four word
   * unpacks: 24 instructions per channel and 64 pixels instead of 42. */
  template <bool Stream>
  ITK_COLORVOLUME_TARGET_AVX512VBMI size_t
  ConvertEightBitVBMI(const TInput * in, TOutput * out, size_t n) const
  {
    const unsigned char * src = reinterpret_cast<const unsigned char *>(in);
    float * dst = reinterpret_cast<float *>(out);
    __m512i plane[4][4];
    for (unsigned int k = 0; k < 4; ++k)
    {
      for (unsigned int r = 0; r < 4; ++r)
      {
        plane[k][r] = _mm512_load_si512(m_TableHalves->planes[k] + 64 * r);
      }
    }
    static constexpr VBMIIndices bytes{};
    __m512i channel[3];
    __mmask64 third[3];
    for (int c = 0; c < 3; ++c)
    {
      channel[c] = _mm512_load_si512(bytes.channel[c]);
      // The bytes that come from the third 64 input bytes (index 128 and above).
      third[c] = _mm512_movepi8_mask(channel[c]);
    }
    const Constants16 k = MakeConstants16();
    const size_t steps = n / 64;
    for (size_t step = 0; step < steps; ++step)
    {
      const unsigned char * p = src + 192 * step;
      const __m512i v0 = _mm512_loadu_si512(p);
      const __m512i v1 = _mm512_loadu_si512(p + 64);
      const __m512i v2 = _mm512_loadu_si512(p + 128);
      __m512 f[3][4];
      for (int c = 0; c < 3; ++c)
      {
        const __m512i code = _mm512_mask_blend_epi8(
          third[c], _mm512_permutex2var_epi8(v0, channel[c], v1), _mm512_permutexvar_epi8(channel[c], v2));
        const __mmask64 top = _mm512_movepi8_mask(code);
        __m512i b[4];
        for (int q = 0; q < 4; ++q)
        {
          b[q] = _mm512_mask_blend_epi8(top,
                                        _mm512_permutex2var_epi8(plane[q][0], code, plane[q][1]),
                                        _mm512_permutex2var_epi8(plane[q][2], code, plane[q][3]));
        }
        const __m512i w01lo = _mm512_unpacklo_epi8(b[0], b[1]);
        const __m512i w01hi = _mm512_unpackhi_epi8(b[0], b[1]);
        const __m512i w23lo = _mm512_unpacklo_epi8(b[2], b[3]);
        const __m512i w23hi = _mm512_unpackhi_epi8(b[2], b[3]);
        f[c][0] = _mm512_castsi512_ps(_mm512_unpacklo_epi16(w01lo, w23lo));
        f[c][1] = _mm512_castsi512_ps(_mm512_unpackhi_epi16(w01lo, w23lo));
        f[c][2] = _mm512_castsi512_ps(_mm512_unpacklo_epi16(w01hi, w23hi));
        f[c][3] = _mm512_castsi512_ps(_mm512_unpackhi_epi16(w01hi, w23hi));
      }
      float * q = dst + 192 * step;
      for (int g = 0; g < 4; ++g)
      {
        // Streaming: the first 16 pixels of every fourth step (one of every 16 lines, every 3 KB)
        // with normal stores. Streaming stores alone took 1.47x the time of normal ones; one
        // normal line in every 1.5, 3 or 3.75 KB 0.96-0.97x, in every 6 KB 1.12x, in every 12 KB
        // 1.23x (interleaved A/B, one thread; the gradient's rows show the same, see
        // StreamCopyAVX512). Measured, not explained.
        LuvOf16(k, f[0][g], f[1][g], f[2][g], q + 48 * g, Stream && (g != 0 || step % 4 != 0));
      }
    }
    if constexpr (Stream)
    {
      _mm_sfence(); // the streaming stores are seen before the threads join
    }
    return 64 * steps;
  }
#endif

  ColorProfile m_Profile;
  RealType m_T[3]{};
  RealType m_D[3]{};
  RealType m_NU[3]{};
  RealType m_NV[3]{};
  bool m_Bounded = false;
  bool m_StreamingStores = false;
  std::shared_ptr<const std::vector<RealType>> m_Table;
  struct EightBitTableHalves
  {
    alignas(64) uint16_t high[256];
    alignas(64) uint16_t low[256];
    alignas(64) uint8_t planes[4][256]; // byte k of each float, for ConvertEightBitVBMI
  };
  std::shared_ptr<const EightBitTableHalves> m_TableHalves;
};
} // end namespace Functor

/** \class RGBToLuvImageFilter
 * \brief Converts an RGB image to CIE L*u*v* (Ebert et al. 2002, section 4.1).
 *
 * Input pixels: RGBPixel<T> or Vector<T, 3> for T in {unsigned char, unsigned short, float,
 * double}; output pixels: Vector<float, 3> or Vector<double, 3> holding (L*, u*, v*), any image
 * dimension. The color space is a ColorProfile: sRGB/D65 by default, the paper's NTSC 1953 /
 * Illuminant C with gamma 2.2 or linear input, or any user primaries or matrix (see
 * ColorProfile for every constant). The numerical policy is Functor::RGBToLuv's: exact CIE
 * constants, black -> (0, 0, 0), no NaN or Inf for any input, float input not clamped.
 *
 * Each thread converts whole scanlines with Functor::RGBToLuv::Convert (table linearisation for
 * 8/16-bit input, then a vectorisable loop; for 8-bit input and float output on AVX-512, a
 * hand-vectorised kernel, with byte permutes where the CPU has AVX-512 VBMI, giving the same
 * bits), scanlines that follow each other in memory as one run, so the output is bit-identical
 * for any number of threads and stream divisions (and for the instruction sets, but for the
 * cube root of the bounded float path on AVX-512, see Functor::RGBToLuv).
 *
 * \sa LuvToRGBImageFilter, ColorProfile
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage>
class ITK_TEMPLATE_EXPORT RGBToLuvImageFilter : public ImageToImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RGBToLuvImageFilter);

  using Self = RGBToLuvImageFilter;
  using Superclass = ImageToImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(RGBToLuvImageFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using InputPixelType = typename InputImageType::PixelType;
  using OutputPixelType = typename OutputImageType::PixelType;
  using OutputImageRegionType = typename OutputImageType::RegionType;
  using FunctorType = Functor::RGBToLuv<InputPixelType, OutputPixelType>;

  static constexpr unsigned int ImageDimension = TOutputImage::ImageDimension;
  static_assert(TInputImage::ImageDimension == TOutputImage::ImageDimension, "input and output dimensions differ");

  /** The RGB color space (default ColorProfile::SRGB()). */
  itkSetMacro(Profile, ColorProfile);
  itkGetConstReferenceMacro(Profile, ColorProfile);

  void
  SetProfileToSRGB()
  {
    this->SetProfile(ColorProfile::SRGB());
  }
  void
  SetProfileToNTSC1953(double gamma = 2.2)
  {
    this->SetProfile(ColorProfile::NTSC1953(gamma));
  }
  void
  SetProfileToNTSC1953Linear()
  {
    this->SetProfile(ColorProfile::NTSC1953Linear());
  }

  /** The functor as used by the last Update() (its tables built from the profile). */
  const FunctorType &
  GetFunctor() const
  {
    return m_Functor;
  }

protected:
  RGBToLuvImageFilter();
  ~RGBToLuvImageFilter() override = default;

  /** An empty input is an error at Update(), not an empty image. */
  void
  GenerateInputRequestedRegion() override
  {
    Superclass::GenerateInputRequestedRegion();
    ColorVolumeDetail::VerifyInputNotEmpty(this);
  }

  void
  VerifyPreconditions() ITKv5_CONST override;

  void
  BeforeThreadedGenerateData() override;

  void
  DynamicThreadedGenerateData(const OutputImageRegionType & outputRegionForThread) override;

  /** Reports progress 1 from the calling thread (worker threads' reports may not reach observers). */
  void
  AfterThreadedGenerateData() override
  {
    this->UpdateProgress(1.0f);
  }

  /** Reuses the previous update's output buffer when nobody else holds it
   * (ColorVolumeDetail::OutputBufferRecycler: no page faults on re-execution or the next piece). */
  void
  AllocateOutputs() override
  {
    m_OutputRecycler.Allocate(this->GetOutput());
  }

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  ColorProfile m_Profile{ ColorProfile::SRGB() };
  FunctorType m_Functor;
  ColorVolumeDetail::OutputBufferRecycler<TOutputImage> m_OutputRecycler;
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkRGBToLuvImageFilter.hxx"
#endif

#endif
