/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRGBToLuvAVX512Kernels_h
#define itkRGBToLuvAVX512Kernels_h

#include "itkColorVolumeFastMath.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace itk
{
/** The hand-vectorised AVX-512 kernels of Functor::RGBToLuv::Convert: for 8-bit input and float
 * output under a bounded profile (Functor::RGBToLuv::IsBounded; the functor chooses between two by
 * ColorVolumeMath::UseAVX512VBMI), and for float input and output through the transfer curve's
 * table (ConvertFloatAVX512). Each does the same operations in the same order as the functor's
 * portable loop on the AVX-512 level (LinearToLuv<true, true> and LinearToLuv<false, false>),
 * hence the same bits.
 * \ingroup ColorVolume
 */
namespace RGBToLuvKernels
{
/** The rows of the functor that map linear RGB to t = Y/Yn, d = X + 15Y + 3Z and 13 nu, 13 nv. */
struct LuvRows
{
  const float * t;
  const float * d;
  const float * nu;
  const float * nv;
};

/** The 8-bit transfer-curve table's floats, split for the kernels' permute lookups: their high and
 * low 16 bits (ConvertEightBitAVX512) and their four bytes (ConvertEightBitVBMI). */
struct EightBitTable
{
  alignas(64) uint16_t high[256];
  alignas(64) uint16_t low[256];
  alignas(64) uint8_t planes[4][256];
};

#if ITK_COLORVOLUME_DISPATCH
/** ColorVolumeMath::FastCbrtUnit on 16 lanes, its table in four registers (Constants16): the
 * same operations in the same order, hence the same bits. */
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE __m512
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

/** ColorVolumeMath::FastCbrt (float) on 16 lanes: the same operations in the same order, hence
 * the same bits (the float conversion rounds to nearest, the integer one truncates, as the casts
 * do). */
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE __m512
Cbrt16(__m512 x)
{
  const __m512 third = _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_castps_si512(x)), _mm512_set1_ps(1.0f / 3.0f));
  __m512 y = _mm512_castsi512_ps(_mm512_sub_epi32(_mm512_set1_epi32(0x54a21d2a), _mm512_cvttps_epi32(third)));
  const __m512 one = _mm512_set1_ps(1.0f);
  __m512 e = _mm512_fnmadd_ps(_mm512_mul_ps(x, y), _mm512_mul_ps(y, y), one);
  __m512 p = _mm512_fmadd_ps(e, _mm512_set1_ps(2.0f / 9.0f), _mm512_set1_ps(1.0f / 3.0f));
  y = _mm512_fmadd_ps(_mm512_mul_ps(y, p), e, y);
  const __m512 c0 = _mm512_mul_ps(_mm512_mul_ps(x, y), y);
  e = _mm512_fnmadd_ps(c0, y, one);
  p = _mm512_fmadd_ps(e, _mm512_set1_ps(5.0f / 9.0f), _mm512_set1_ps(2.0f / 3.0f));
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
  __m512i fromAB[3], fromC[3];
  __mmask16 cLanes[3];
};

/** The table lookup of 32 lanes of 16-bit byte values (0..255), as the high and the low 16 bits
 * of the 256 floats, each half in eight registers of 32 words: vpermt2w picks among 64 entries
 * by the index's low six bits and two blends on bits 6 and 7 choose among the four results
 * (cheaper than a 16-lane gather or a lookup of whole floats, docs/performance.md). */
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE __m512i
LookupHalves(const __m512i * half, __m512i index, __mmask32 bit6, __mmask32 bit7)
{
  const __m512i q0 = _mm512_mask_blend_epi16(
    bit6, _mm512_permutex2var_epi16(half[0], index, half[1]), _mm512_permutex2var_epi16(half[2], index, half[3]));
  const __m512i q1 = _mm512_mask_blend_epi16(
    bit6, _mm512_permutex2var_epi16(half[4], index, half[5]), _mm512_permutex2var_epi16(half[6], index, half[7]));
  return _mm512_mask_blend_epi16(bit7, q0, q1);
}

/** fma(row[2], b, fma(row[1], g, row[0] r)), as the portable loop evaluates it. */
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE __m512
Dot16(const __m512 * row, __m512 r, __m512 g, __m512 b)
{
  return _mm512_fmadd_ps(row[2], b, _mm512_fmadd_ps(row[1], g, _mm512_mul_ps(row[0], r)));
}

/** The 16 pixels' planar L*, u*, v* interleaved by two permutes per output vector and stored at \a q
 * (48 floats; with streaming stores if \a stream, q then at a 64-byte line). */
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
StoreInterleaved16(const Constants16 & k, __m512 L, __m512 u, __m512 v, float * q, bool stream)
{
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

/** LinearToLuv<true, true> of 16 pixels (m_Bounded: the kernels run only then), then their
 * interleaved store at \a q (48 floats; with streaming stores if \a stream, q then at a
 * 64-byte line). The cube root is taken of t itself: below epsilon (where the portable loop
 * takes it of epsilon) it is not used, and it is finite there. The masked division gives 0
 * for d = 0 as the portable select does. */
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
LuvOf16(const Constants16 & k, __m512 R, __m512 G, __m512 B, float * q, bool stream)
{
  const __m512 t = Dot16(k.t, R, G, B);
  const __m512 d = Dot16(k.d, R, G, B);
  const __m512 nu = Dot16(k.nu, R, G, B);
  const __m512 nv = Dot16(k.nv, R, G, B);
  const __m512 c = CbrtUnit16(k.cbrtA, k.cbrtB, t);
  const __mmask16 above =
    _mm512_cmp_ps_mask(t, _mm512_set1_ps(static_cast<float>(ColorVolumeMath::CIEEpsilon)), _CMP_GT_OQ);
  const __m512 L = _mm512_mask_blend_ps(above,
                                        _mm512_mul_ps(_mm512_set1_ps(static_cast<float>(ColorVolumeMath::CIEKappa)), t),
                                        _mm512_fmsub_ps(_mm512_set1_ps(116.0f), c, _mm512_set1_ps(16.0f)));
  const __mmask16 nonzero = _mm512_cmp_ps_mask(d, _mm512_setzero_ps(), _CMP_NEQ_UQ);
  const __m512 s = _mm512_maskz_div_ps(nonzero, L, d);
  const __m512 u = _mm512_mul_ps(nu, s);
  const __m512 v = _mm512_mul_ps(nv, s);
  StoreInterleaved16(k, L, u, v, q, stream);
}

/** LinearToLuv<false, false> of \a W groups of 16 float pixels (any profile: d = 0 gives u* = v* =
 * 0, the quotients 13 nu / d and 13 nv / d saturate at +-\a qmax), then their interleaved store
 * at \a q (48 W floats) as in LuvOf16, group 0 with streaming stores if \a streamFirst, the others
 * if \a stream. t is finite here (linear light of clamped input), so max(t, epsilon) is the
 * portable select; its cube root is FastCbrtUnit, and FastCbrt in the lanes where it is 2 or more
 * (computed only when a lane is); the clamps are one vrangeps each (of q and qmax the one of
 * smaller magnitude, with q's sign: min(max(q, -qmax), qmax)); the masked divisions give 0 where
 * d = 0 as the portable selects do. Each step is written for the W groups in turn, the cube
 * roots first: the chain from t to the store is long (some 60 cycles), and the groups' steps side
 * by side keep the scheduler fed (1.15x faster for W = 4 than one group after the other). */
template <int W>
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
LuvGeneral(const Constants16 & k,
           __m512 qmax,
           const __m512 * R,
           const __m512 * G,
           const __m512 * B,
           float * q,
           bool stream,
           bool streamFirst)
{
  const __m512 epsilon = _mm512_set1_ps(static_cast<float>(ColorVolumeMath::CIEEpsilon));
  const __m512 two = _mm512_set1_ps(2.0f);
  __m512 t[W], x[W], c[W];
  __mmask16 large = 0;
  for (int w = 0; w < W; ++w)
  {
    t[w] = Dot16(k.t, R[w], G[w], B[w]);
    x[w] = _mm512_max_ps(t[w], epsilon);
  }
  for (int w = 0; w < W; ++w)
  {
    c[w] = CbrtUnit16(k.cbrtA, k.cbrtB, x[w]);
    large |= _mm512_cmp_ps_mask(x[w], two, _CMP_GE_OQ);
  }
  if (large != 0)
  {
    for (int w = 0; w < W; ++w)
    {
      c[w] = _mm512_mask_mov_ps(c[w], _mm512_cmp_ps_mask(x[w], two, _CMP_GE_OQ), Cbrt16(x[w]));
    }
  }
  __m512 qu[W], qv[W];
  for (int w = 0; w < W; ++w)
  {
    const __m512 d = Dot16(k.d, R[w], G[w], B[w]);
    const __mmask16 nonzero = _mm512_cmp_ps_mask(d, _mm512_setzero_ps(), _CMP_NEQ_UQ);
    qu[w] = _mm512_range_ps(_mm512_maskz_div_ps(nonzero, Dot16(k.nu, R[w], G[w], B[w]), d), qmax, 0x02);
    qv[w] = _mm512_range_ps(_mm512_maskz_div_ps(nonzero, Dot16(k.nv, R[w], G[w], B[w]), d), qmax, 0x02);
  }
  for (int w = 0; w < W; ++w)
  {
    const __mmask16 above = _mm512_cmp_ps_mask(t[w], epsilon, _CMP_GT_OQ);
    const __m512 L = _mm512_mask_mul_ps(_mm512_fmadd_ps(_mm512_set1_ps(116.0f), c[w], _mm512_set1_ps(-16.0f)),
                                        static_cast<__mmask16>(~above),
                                        _mm512_set1_ps(static_cast<float>(ColorVolumeMath::CIEKappa)),
                                        t[w]);
    const __m512 u = _mm512_mul_ps(L, qu[w]);
    const __m512 v = _mm512_mul_ps(L, qv[w]);
    StoreInterleaved16(k, L, u, v, q + 48 * w, w == 0 ? streamFirst : stream);
  }
}

/** Two permutes per channel: the planar channels of the 16 interleaved float pixels at \a p. */
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
Deinterleave16(const Constants16 & k, const float * p, __m512 & R, __m512 & G, __m512 & B)
{
  const __m512 a = _mm512_load_ps(p);
  const __m512 b = _mm512_load_ps(p + 16);
  const __m512 c = _mm512_load_ps(p + 32);
  __m512 * channel[3] = { &R, &G, &B };
  for (int h = 0; h < 3; ++h)
  {
    *channel[h] = _mm512_mask_permutexvar_ps(_mm512_permutex2var_ps(a, k.fromAB[h], b), k.cLanes[h], k.fromC[h], c);
  }
}

/** The permute indices of ConvertEightBitAVX512, computed at compile time (the kernel is called
 * once per scanline: nothing is built per call but the broadcasts).
 * - word, shift: word lane w = 8 j + m (j: 128-bit lane, m < 8) carries pixel 4 j + m for m < 4
 *   and 16 + 4 j + m - 4 otherwise, which the unpacks (within 128-bit lanes) put in order.
 *   Channel c of pixel p is byte 3 p + c: word (3 p + c) / 2 of the 96 bytes, shifted by 8 if odd.
 * - fromLu, fromV, vLanes: output vector j, lane i holds component (16 j + i) mod 3 of pixel
 *   (16 j + i) / 3: L* or u* by one two-source permute (index bit 4 picks u*), then v* into its
 *   lanes by a masked one.
 * - fromAB, fromC, cLanes: the inverse for 16 interleaved float pixels in three vectors a, b, c:
 *   component j of pixel i (float 3 i + j) by a two-source permute of a and b, then from c into
 *   the lanes whose float is beyond the first 32 by a masked one. */
struct KernelIndices
{
  alignas(64) uint16_t word[3][32]{};
  alignas(64) uint16_t shift[3][32]{};
  alignas(64) int32_t fromLu[3][16]{};
  alignas(64) int32_t fromV[3][16]{};
  uint32_t vLanes[3]{};
  alignas(64) int32_t fromAB[3][16]{};
  alignas(64) int32_t fromC[3][16]{};
  uint32_t cLanes[3]{};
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
        // The inverse: component c of pixel i is float 3 i + c of three input vectors.
        const int f = 3 * i + c;
        fromAB[c][i] = f < 32 ? f : 0;
        fromC[c][i] = f < 32 ? 0 : f - 32;
        cLanes[c] |= (f < 32 ? 0u : 1u) << i;
      }
    }
  }
};

/** The constants of LuvOf16 for a profile's rows. */
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE Constants16
MakeConstants16(const LuvRows & rows)
{
  static constexpr KernelIndices indices{};
  Constants16 k;
  for (int c = 0; c < 3; ++c)
  {
    k.t[c] = _mm512_set1_ps(rows.t[c]);
    k.d[c] = _mm512_set1_ps(rows.d[c]);
    k.nu[c] = _mm512_set1_ps(rows.nu[c]);
    k.nv[c] = _mm512_set1_ps(rows.nv[c]);
    k.fromLu[c] = _mm512_load_si512(indices.fromLu[c]);
    k.fromV[c] = _mm512_load_si512(indices.fromV[c]);
    k.vLanes[c] = static_cast<__mmask16>(indices.vLanes[c]);
    k.fromAB[c] = _mm512_load_si512(indices.fromAB[c]);
    k.fromC[c] = _mm512_load_si512(indices.fromC[c]);
    k.cLanes[c] = static_cast<__mmask16>(indices.cLanes[c]);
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
 * it uses std::fma, so the kernel and the portable loop give the same bits. Instead of lane by
 * lane table lookups and planar staging, each channel's 32 bytes are taken out of the 96 input bytes
 * as 16-bit words by one two-source word permute, a shift and a mask, looked up
 * (LookupHalves), and the halves joined into floats by two unpacks; the word lanes are ordered
 * so that the unpacks give pixels 0..15 and 16..31 in order. The results are interleaved by two
 * permutes per output vector. */
template <bool Stream>
ITK_COLORVOLUME_TARGET_AVX512 size_t
ConvertEightBitAVX512(const LuvRows & rows,
                      const EightBitTable & table,
                      const unsigned char * src,
                      float * dst,
                      size_t n)
{
  __m512i hi[8], lo[8];
  for (unsigned int r = 0; r < 8; ++r)
  {
    hi[r] = _mm512_load_si512(table.high + 32 * r);
    lo[r] = _mm512_load_si512(table.low + 32 * r);
  }
  static constexpr KernelIndices indices{};
  __m512i word[3], shift[3];
  for (int c = 0; c < 3; ++c)
  {
    word[c] = _mm512_load_si512(indices.word[c]);
    shift[c] = _mm512_load_si512(indices.shift[c]);
  }
  const Constants16 k = MakeConstants16(rows);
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
ConvertEightBitVBMI(const LuvRows & rows, const EightBitTable & table, const unsigned char * src, float * dst, size_t n)
{
  __m512i plane[4][4];
  for (unsigned int k = 0; k < 4; ++k)
  {
    for (unsigned int r = 0; r < 4; ++r)
    {
      plane[k][r] = _mm512_load_si512(table.planes[k] + 64 * r);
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
  const Constants16 k = MakeConstants16(rows);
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
      // with normal stores: streamed lines alone are slower than with one normal line every
      // few KB (docs/performance.md; the gradient's rows behave the same, StreamCopyAVX512).
      LuvOf16(k, f[0][g], f[1][g], f[2][g], q + 48 * g, Stream && (g != 0 || step % 4 != 0));
    }
  }
  if constexpr (Stream)
  {
    _mm_sfence(); // the streaming stores are seen before the threads join
  }
  return 64 * steps;
}

/** Float RGB -> float L*u*v* on AVX-512, 16 pixels per step; returns how many pixels it converted
 * (a multiple of 16; Convert does the rest). The functor's portable loop in blocks of 256 pixels
 * (ConvertBlocks with LinearToLuv<false, false>), the same operations in the same order, hence the
 * same bits: \a linearize(in, out, count) takes the block's interleaved components to linear
 * light (the functor's LinearizeCurveLine: the curve table, FastPow where it does not cover a
 * value), then each 16 pixels are de-interleaved by two permutes per channel, converted in
 * registers (LuvGeneral) and interleaved into \a dst; with streaming stores if \a Stream
 * (dst then at a 64-byte line), 16 pixels of every 256 stored normally as in ConvertEightBitVBMI. */
template <bool Stream, typename TLinearize>
ITK_COLORVOLUME_TARGET_AVX512 size_t
ConvertFloatAVX512(const LuvRows & rows,
                   float qmax,
                   const TLinearize & linearize,
                   const float * src,
                   float * dst,
                   size_t n)
{
  const Constants16 k = MakeConstants16(rows);
  const __m512 quotientLimit = _mm512_set1_ps(qmax);
  constexpr size_t Block = 256;
  constexpr size_t PrefetchAhead = 3 * 4 * Block; // floats
  alignas(64) float linear[3 * Block];
  const size_t total = n / 16 * 16;
  for (size_t start = 0; start < total; start += Block)
  {
    const size_t m = std::min(Block, total - start);
    linearize(src + 3 * start, linear, 3 * m);
    // Four groups of 16 pixels at a time (LuvGeneral), the block's last groups one by one.
    size_t j = 0;
    for (; j + 64 <= m; j += 64)
    {
      // The input four blocks ahead, a line at a time beside the arithmetic: from memory 1.14 ->
      // 1.08 ns per pixel (a prefetch never faults, beyond the input's end too).
      for (size_t line = 0; line < 12; ++line)
      {
        _mm_prefetch(reinterpret_cast<const char *>(src + 3 * (start + j) + PrefetchAhead + 16 * line), _MM_HINT_T0);
      }
      __m512 R[4], G[4], B[4];
      for (int w = 0; w < 4; ++w)
      {
        Deinterleave16(k, linear + 3 * j + 48 * w, R[w], G[w], B[w]);
      }
      LuvGeneral<4>(k, quotientLimit, R, G, B, dst + 3 * (start + j), Stream, Stream && j != 0);
    }
    for (; j < m; j += 16)
    {
      __m512 R, G, B;
      Deinterleave16(k, linear + 3 * j, R, G, B);
      LuvGeneral<1>(k, quotientLimit, &R, &G, &B, dst + 3 * (start + j), Stream, Stream && j != 0);
    }
  }
  if constexpr (Stream)
  {
    _mm_sfence(); // the streaming stores are seen before the threads join
  }
  return total;
}
#endif
} // end namespace RGBToLuvKernels
} // end namespace itk

#endif
