/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorDistanceGradientKernels_h
#define itkColorDistanceGradientKernels_h

#include "itkColorVolumeDispatch.h"
#include "itkIntTypes.h"
#include "itkNumericTraits.h"
#include "itkPixelTraits.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

/** The kernels of ColorDistanceGradientFilter: the portable line kernel (dispatched through
 * ColorVolumeMath::Dispatch) and, for 3-component float pixels in 3-D, the AVX-512 line kernel,
 * which gives the same bits. */
namespace itk
{
namespace ColorVolumeDetail
{
/** Component c of a pixel, as \a TReal: FixedArray-like pixels are indexed, scalars are themselves. */
template <typename TReal, typename TPixel>
ITK_COLORVOLUME_ALWAYS_INLINE TReal
Component(const TPixel & p, unsigned int c)
{
  if constexpr (std::is_arithmetic<TPixel>::value)
  {
    (void)c;
    return static_cast<TReal>(p);
  }
  else
  {
    return static_cast<TReal>(p[c]);
  }
}

/** A weighted component difference, or 0 where it is not finite (non-finite input, or finite input
 * whose difference overflows): a non-finite voxel adds no edge. Integer input needs no test. */
template <typename TReal, typename TPixel>
ITK_COLORVOLUME_ALWAYS_INLINE TReal
FiniteDifference(const TPixel & a, const TPixel & b, unsigned int c, TReal weight)
{
  const TReal d = (Component<TReal>(a, c) - Component<TReal>(b, c)) * weight;
  if constexpr (std::is_floating_point<typename NumericTraits<TPixel>::ValueType>::value)
  {
    return std::abs(d) <= NumericTraits<TReal>::max() ? d : TReal(0); // false for NaN
  }
  else
  {
    return d;
  }
}

/** \a v where it is at most the type's maximum, else the maximum (Inf and overflow saturate). */
template <typename TReal>
ITK_COLORVOLUME_ALWAYS_INLINE TReal
SaturateAtMax(TReal v)
{
  return v <= NumericTraits<TReal>::max() ? v : NumericTraits<TReal>::max();
}

/** |W (a - b)|, saturated at the type's maximum (infinite only when finite differences overflow
 * when squared): the one distance of the interior and the boundary faces. */
template <typename TReal, unsigned int VComponents, typename TPixel>
ITK_COLORVOLUME_ALWAYS_INLINE TReal
ColorDistance(const TPixel & a, const TPixel & b, const TReal * weights)
{
  TReal acc = 0;
  for (unsigned int c = 0; c < VComponents; ++c)
  {
    const TReal d = FiniteDifference<TReal>(a, b, c, weights[c]);
    acc += d * d;
  }
  return SaturateAtMax(std::sqrt(acc));
}

/** A distance times the axis scale, saturated again (a scale above 1, a spacing below 0.5, would
 * take a saturated distance to Inf). */
template <typename TReal>
ITK_COLORVOLUME_ALWAYS_INLINE TReal
ScaledDistance(TReal distance, TReal scale)
{
  return SaturateAtMax(distance * scale);
}

/** n voxels of one scanline: out[i][k] = scale[k] |W (in[i + hi_k] - in[i + lo_k])|, every
 * neighbour buffered (hi_k = s_k and lo_k = -s_k inside; 0 on a side clamped to the buffered
 * region). A plain loop that vectorises (dispatched below). */
template <typename TReal,
          unsigned int VDimension,
          unsigned int VComponents,
          typename TInputPixel,
          typename TOutputPixel>
ITK_COLORVOLUME_ALWAYS_INLINE void
ColorDistanceGradientLine(const TInputPixel * in,
                          TOutputPixel * out,
                          size_t n,
                          const OffsetValueType * hi,
                          const OffsetValueType * lo,
                          const TReal * weights,
                          const TReal * scale)
{
  for (size_t i = 0; i < n; ++i)
  {
    for (unsigned int k = 0; k < VDimension; ++k)
    {
      const TInputPixel & a = in[OffsetValueType(i) + hi[k]];
      const TInputPixel & b = in[OffsetValueType(i) + lo[k]];
      out[i][k] = static_cast<typename TOutputPixel::ValueType>(
        ScaledDistance<TReal>(ColorDistance<TReal, VComponents>(a, b, weights), scale[k]));
    }
  }
}

/** ColorDistanceGradientLine for ColorVolumeMath::Dispatch. */
template <typename TReal, unsigned int VDimension, unsigned int VComponents>
struct ColorDistanceGradientLineKernel
{
  template <typename TInputPixel, typename TOutputPixel>
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const TInputPixel * in,
      TOutputPixel * out,
      size_t n,
      const OffsetValueType * hi,
      const OffsetValueType * lo,
      const TReal * weights,
      const TReal * scale)
  {
    ColorDistanceGradientLine<TReal, VDimension, VComponents>(in, out, n, hi, lo, weights, scale);
  }
};
#if ITK_COLORVOLUME_DISPATCH
/** The permutes of ColorDistanceGradientBlockAVX512, as lane indices. */
struct alignas(64) ColorDistanceGradientPermutes
{
  int32_t gatherLow[3][16], gatherHigh[3][16], scatterLow[3][16], scatterHigh[3][16];
};

constexpr ColorDistanceGradientPermutes
MakeColorDistanceGradientPermutes()
{
  ColorDistanceGradientPermutes t{};
  for (int j = 0; j < 3; ++j)
  {
    for (int l = 0; l < 16; ++l)
    {
      // Component j of pixel l is float 3 l + j of the 48: in (Q0, Q1) below 32, else Q2.
      const int f = 3 * l + j;
      t.gatherLow[j][l] = f < 32 ? f : 0;
      t.gatherHigh[j][l] = f < 32 ? l : 16 + (f - 32);
      // Output vector j, lane l holds component c = p % 3 of pixel v = p / 3, p = 16 j + l.
      const int p = 16 * j + l, v = p / 3, c = p % 3;
      t.scatterLow[j][l] = c == 0 ? v : (c == 1 ? 16 + v : 0);
      t.scatterHigh[j][l] = c == 2 ? 16 + v : l;
    }
  }
  return t;
}

/** The constants of ColorDistanceGradientLine3DFloat3AVX512, in registers for its blocks. */
struct ColorDistanceGradientAVX512Constants
{
  __m512 W[3];
  __m512i GL[3], GH[3], SL[3], SH[3];
  __m512 Scale[3];
};

/** One block of 16 pixels of ColorDistanceGradientLine3DFloat3AVX512, from pixel \a i: the
 * component differences are taken on the interleaved pixels as they lie in memory (a pixel
 * difference is an element-wise difference, so no pixel is de-interleaved before it), weighted,
 * zeroed where not finite and squared; only the squares are gathered into one vector per
 * component (two two-source permutes each) and summed, and the three axes' results interleaved
 * back. The same operations in the same order as ColorDistanceGradientLine, so the same bits. */
template <bool VWeighted, bool VScaled>
ITK_COLORVOLUME_TARGET_AVX512 ITK_COLORVOLUME_ALWAYS_INLINE void
ColorDistanceGradientBlockAVX512(const float * in,
                                 float * out,
                                 OffsetValueType i,
                                 const OffsetValueType (&hi)[3],
                                 const OffsetValueType (&lo)[3],
                                 const ColorDistanceGradientAVX512Constants & k3,
                                 bool clampLow = false,
                                 bool clampHigh = false)
{
  const __m512 largest = _mm512_set1_ps(std::numeric_limits<float>::max());
  // NaN (quiet or signalling) or +-Inf, for _mm512_fpclass_ps_mask.
  constexpr int NotFinite = 0x01 | 0x08 | 0x10 | 0x80;
  __m512 r[3];
  for (int k = 0; k < 3; ++k)
  {
    const float * a = in + 3 * (i + hi[k]);
    const float * b = in + 3 * (i + lo[k]);
    __m512 q[3];
    for (int j = 0; j < 3; ++j)
    {
      // Clamped along x (the block's first pixel is the first of the buffered line, or its last
      // pixel the last): that pixel's missing neighbour is the pixel itself, whose floats lie in the
      // same lanes of the block's own pixels; the missing one is masked off, so never read.
      const __m512 av = k == 0 && j == 2 && clampHigh
                          ? _mm512_mask_loadu_ps(_mm512_loadu_ps(in + 3 * i + 32), 0x1fff, a + 32)
                          : _mm512_loadu_ps(a + 16 * j);
      const __m512 bv = k == 0 && j == 0 && clampLow ? _mm512_mask_loadu_ps(_mm512_loadu_ps(in + 3 * i), 0xfff8, b)
                                                     : _mm512_loadu_ps(b + 16 * j);
      __m512 d = _mm512_sub_ps(av, bv);
      if constexpr (VWeighted)
      {
        d = _mm512_mul_ps(d, k3.W[j]);
      }
      // Squared, and 0 where d is not finite (a finite d may still square to Inf: kept, as in the
      // scalar kernel's |d| <= max test). The square and the class test run side by side: out of
      // cache the loop waits on memory, and a shorter chain per block lets more blocks, and so
      // more loads, be in flight.
      q[j] = _mm512_mask_mov_ps(_mm512_mul_ps(d, d), _mm512_fpclass_ps_mask(d, NotFinite), _mm512_setzero_ps());
    }
    __m512 p[3];
    for (int c = 0; c < 3; ++c)
    {
      p[c] = _mm512_permutex2var_ps(_mm512_permutex2var_ps(q[0], k3.GL[c], q[1]), k3.GH[c], q[2]);
    }
    const __m512 m = _mm512_sqrt_ps(_mm512_add_ps(_mm512_add_ps(p[0], p[1]), p[2]));
    // Saturated at the largest float: the minimum is the scalar kernel's v <= max ? v : max, as
    // it returns its second operand where the first is NaN (0 times an infinite scale).
    const __m512 saturated = _mm512_min_ps(m, largest);
    if constexpr (VScaled)
    {
      r[k] = _mm512_min_ps(_mm512_mul_ps(saturated, k3.Scale[k]), largest);
    }
    else
    {
      r[k] = saturated;
    }
  }
  float * o = out + 3 * i;
  for (int j = 0; j < 3; ++j)
  {
    const __m512 v = _mm512_permutex2var_ps(_mm512_permutex2var_ps(r[0], k3.SL[j], r[1]), k3.SH[j], r[2]);
    _mm512_storeu_ps(o + 16 * j, v);
  }
}

/** A line of 3-component float pixels in 3-D with float output, on AVX-512, 16 pixels per block
 * (ColorDistanceGradientBlockAVX512). A line of at least 16 pixels is covered by blocks only:
 * where the last block would run past the line, it starts 16 pixels before the line's end instead
 * and computes again a few pixels of the block before it, which it overwrites with the same bits
 * (the input is not the output). With \a clampLow the line's first pixel, with \a clampHigh its
 * last, is on the end of the buffered line, its x neighbour clamped; both need n >= 16. Shorter
 * lines go through ColorDistanceGradientLine. */
template <bool VWeighted, bool VScaled, typename TInputPixel, typename TOutputPixel>
ITK_COLORVOLUME_TARGET_AVX512 void
ColorDistanceGradientLine3DFloat3AVX512(const TInputPixel * inPixels,
                                        TOutputPixel * outPixels,
                                        size_t n,
                                        const OffsetValueType * hiOffsets,
                                        const OffsetValueType * loOffsets,
                                        const float * weights,
                                        const float * scale,
                                        bool clampLow = false,
                                        bool clampHigh = false)
{
  static_assert(sizeof(TInputPixel) == 3 * sizeof(float) && sizeof(TOutputPixel) == 3 * sizeof(float),
                "packed 3-component float pixels");
  if (n < 16) // never with a clamped end
  {
    ColorDistanceGradientLine<float, 3, 3>(inPixels, outPixels, n, hiOffsets, loOffsets, weights, scale);
    return;
  }
  const float * in = reinterpret_cast<const float *>(inPixels);
  float * out = reinterpret_cast<float *>(outPixels);
  // Local copies: the compiler cannot tell that the output stores leave the offsets alone.
  const OffsetValueType hi[3] = { hiOffsets[0], hiOffsets[1], hiOffsets[2] };
  const OffsetValueType lo[3] = { loOffsets[0], loOffsets[1], loOffsets[2] };
  alignas(64) float w[3][16];
  for (int j = 0; j < 3; ++j)
  {
    for (int l = 0; l < 16; ++l)
    {
      w[j][l] = weights[(16 * j + l) % 3];
    }
  }
  static constexpr ColorDistanceGradientPermutes tables = MakeColorDistanceGradientPermutes();
  ColorDistanceGradientAVX512Constants k3;
  for (int j = 0; j < 3; ++j)
  {
    k3.W[j] = _mm512_load_ps(w[j]);
    k3.GL[j] = _mm512_load_si512(tables.gatherLow[j]);
    k3.GH[j] = _mm512_load_si512(tables.gatherHigh[j]);
    k3.SL[j] = _mm512_load_si512(tables.scatterLow[j]);
    k3.SH[j] = _mm512_load_si512(tables.scatterHigh[j]);
    k3.Scale[j] = _mm512_set1_ps(scale[j]);
  }
  const OffsetValueType last = OffsetValueType(n) - 16;
  // The next slice's line (hi[2]) is the one stream that comes from memory (the others were read
  // one or two lines ago): fetched 24 blocks ahead (into the next line at a line's end), as the
  // hardware prefetcher restarts at every page.
  constexpr OffsetValueType PrefetchFloats = 3 * 16 * 24;
  const auto prefetch = [](const float * ahead) {
    _mm_prefetch(reinterpret_cast<const char *>(ahead), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char *>(ahead) + 64, _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char *>(ahead) + 128, _MM_HINT_T0);
  };
  prefetch(in + 3 * hi[2] + PrefetchFloats);
  ColorDistanceGradientBlockAVX512<VWeighted, VScaled>(in, out, 0, hi, lo, k3, clampLow, clampHigh && last == 0);
  for (OffsetValueType i = 16; i < last; i += 16)
  {
    prefetch(in + 3 * (i + hi[2]) + PrefetchFloats);
    ColorDistanceGradientBlockAVX512<VWeighted, VScaled>(in, out, i, hi, lo, k3);
  }
  if (last > 0)
  {
    ColorDistanceGradientBlockAVX512<VWeighted, VScaled>(in, out, last, hi, lo, k3, false, clampHigh);
  }
}

#endif

#if ITK_COLORVOLUME_DISPATCH
/** ColorDistanceGradientLine3DFloat3AVX512 with its weighting and scaling compiled in or out:
 * unit weights and scales (the defaults) skip their multiplies (x * 1 is x, bit for bit). */
template <typename TInputPixel, typename TOutputPixel>
void
ColorDistanceGradientLine3DFloat3AVX512Any(const TInputPixel * in,
                                           TOutputPixel * out,
                                           size_t n,
                                           const OffsetValueType * hi,
                                           const OffsetValueType * lo,
                                           const float * weights,
                                           const float * scale,
                                           bool clampLow,
                                           bool clampHigh)
{
  const bool weighted = weights[0] != 1.0f || weights[1] != 1.0f || weights[2] != 1.0f;
  const bool scaled = scale[0] != 1.0f || scale[1] != 1.0f || scale[2] != 1.0f;
  const auto run = [&](auto w, auto s) {
    ColorDistanceGradientLine3DFloat3AVX512<decltype(w)::value, decltype(s)::value>(
      in, out, n, hi, lo, weights, scale, clampLow, clampHigh);
  };
  if (weighted)
  {
    scaled ? run(std::true_type{}, std::true_type{}) : run(std::true_type{}, std::false_type{});
  }
  else
  {
    scaled ? run(std::false_type{}, std::true_type{}) : run(std::false_type{}, std::false_type{});
  }
}
#endif

/** Whether ColorDistanceGradientLine3DFloat3AVX512 applies to these types. */
template <unsigned int VDimension, unsigned int VComponents, typename TInputPixel, typename TOutputPixel>
constexpr bool UseInterleavedGradientKernel =
  VDimension == 3 && VComponents == 3 &&
  std::is_same<typename PixelTraits<TInputPixel>::ValueType, float>::value &&
    std::is_same<typename PixelTraits<TOutputPixel>::ValueType, float>::value &&
  sizeof(TInputPixel) == 12 && sizeof(TOutputPixel) == 12;

/** Voxels [xa, xb] of one line of the gradient: \a in points at voxel xa, \a hi and \a lo hold
 * the offsets of its neighbours along axes 1..N-1 (0 where a side is clamped; entry 0 is set
 * here), \a firstX and \a lastX bound the buffered line. Neighbours outside the buffered region
 * are clamped to it (zero-flux Neumann): every voxel but the line's clamped ends goes through the
 * vectorised line kernel, the ends one by one (the AVX-512 kernel, \a avx512, for 3-component
 * float pixels clamps them itself). ColorDistanceGradientFilter's lines and those of the fused
 * photographic opacity (PhotographicDetail::FusedOpacity) are this one function. */
template <typename TReal,
          unsigned int VDimension,
          unsigned int VComponents,
          typename TInputPixel,
          typename TOutputPixel>
void
ColorDistanceGradientClampedLine(const TInputPixel * in,
                                 TOutputPixel * out,
                                 IndexValueType xa,
                                 IndexValueType xb,
                                 IndexValueType firstX,
                                 IndexValueType lastX,
                                 OffsetValueType * hi,
                                 OffsetValueType * lo,
                                 const TReal * weights,
                                 const TReal * scale,
                                 bool avx512)
{
#if ITK_COLORVOLUME_DISPATCH
  if constexpr (UseInterleavedGradientKernel<VDimension, VComponents, TInputPixel, TOutputPixel>)
  {
    if (avx512 && xb - xa + 1 >= 16)
    {
      hi[0] = 1;
      lo[0] = -1;
      ColorDistanceGradientLine3DFloat3AVX512Any(in,
                                                 out,
                                                 size_t(xb - xa + 1),
                                                 static_cast<const OffsetValueType *>(hi),
                                                 static_cast<const OffsetValueType *>(lo),
                                                 weights,
                                                 scale,
                                                 xa == firstX,
                                                 xb == lastX);
      return;
    }
  }
#endif
  (void)avx512;
  const auto clamped = [&](IndexValueType from, IndexValueType to) {
    for (IndexValueType x = from; x <= to; ++x)
    {
      hi[0] = x < lastX ? 1 : 0;
      lo[0] = x > firstX ? -1 : 0;
      const TInputPixel * p = in + (x - xa);
      TOutputPixel value;
      for (unsigned int k = 0; k < VDimension; ++k)
      {
        value[k] = static_cast<typename TOutputPixel::ValueType>(
          ScaledDistance<TReal>(ColorDistance<TReal, VComponents>(p[hi[k]], p[lo[k]], weights), scale[k]));
      }
      out[x - xa] = value;
    }
  };
  const IndexValueType ia = std::max(xa, firstX + 1);
  const IndexValueType ib = std::min(xb, lastX - 1);
  if (ia > ib)
  {
    clamped(xa, xb);
    return;
  }
  clamped(xa, ia - 1);
  hi[0] = 1;
  lo[0] = -1;
  ColorVolumeMath::Dispatch<ColorDistanceGradientLineKernel<TReal, VDimension, VComponents>>(
    in + (ia - xa),
    out + (ia - xa),
    size_t(ib - ia + 1),
    static_cast<const OffsetValueType *>(hi),
    static_cast<const OffsetValueType *>(lo),
    weights,
    scale);
  clamped(ib + 1, xb);
}
} // namespace ColorVolumeDetail
} // end namespace itk

#endif
