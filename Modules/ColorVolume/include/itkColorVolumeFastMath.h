/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeFastMath_h
#define itkColorVolumeFastMath_h

#include "itkColorVolumeDispatch.h"

#include <cmath>
#include <cstdint>
#include <cstring>

namespace itk
{
/** Small numerical kernels shared by the ColorVolume filters, written as plain branch-free code
 * so that loops calling them vectorise on every dispatch level.
 * \ingroup ColorVolume
 */
namespace ColorVolumeMath
{
/** CIE constants, exactly: epsilon = (6/29)^3, kappa = (29/3)^3. */
constexpr double CIEEpsilon = 216.0 / 24389.0;
constexpr double CIEKappa = 24389.0 / 27.0;

/** Cube root of a positive, normal float \a x, without a division. A bit-level first guess of
 * x^(-1/3) (x's bits, as an integer, divided by 3 through a float multiply so that it vectorises
 * with plain SSE2; relative error below 3.5 %, so e = 1 - x y^3 is below 0.11) is refined by one
 * second-order step for the inverse cube root, y <- y (1 - e)^(-1/3) ~ y (1 + e/3 + 2 e^2/9)
 * (e becomes about 0.5 e^3, below 7e-4), and the cube root c0 = x y^2 by one second-order step of
 * its own, c0 (1 - e)^(-2/3) ~ c0 (1 + 2 e/3 + 5 e^2/9) with e = 1 - c0 y, which also removes
 * two thirds of c0's rounding. Every e is formed by one fused multiply-add (std::fma), so it is
 * nearly exact. Over every float in [epsilon, FLT_MAX] the relative error is below 1e-7 (under
 * one ulp; tested against the double cube root). 16 operations, no division.
 * std::fma is one instruction on the AVX2 and AVX-512 levels (and vectorises); on the SSE2
 * baseline it is a call to libm's, which gives the same correctly rounded result, so every level
 * gives the same bits. Callers clamp the argument to a positive range first (L* only needs
 * x >= epsilon). */
ITK_COLORVOLUME_ALWAYS_INLINE float
FastCbrt(float x)
{
  int32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  bits = 0x54a21d2a - static_cast<int32_t>(static_cast<float>(bits) * (1.0f / 3.0f));
  float y;
  std::memcpy(&y, &bits, sizeof(y));
  float e = std::fma(-(x * y), y * y, 1.0f);
  float p = std::fma(e, 2.0f / 9.0f, 1.0f / 3.0f);
  y = std::fma(y * p, e, y);
  const float c0 = (x * y) * y;
  e = std::fma(-c0, y, 1.0f);
  p = std::fma(e, 5.0f / 9.0f, 2.0f / 3.0f);
  return std::fma(c0 * p, e, c0);
}

/** The first guess of FastCbrtUnit: x^(-1/3) ~ a[i] + b[i] x on 32 intervals of [2^-7, 2), i
 * being bits 21-25 of x (the last two bits of the exponent and the first two of the mantissa:
 * 8 binades of 4 intervals each). The lines are least-squares fits of the relative error (their
 * worst error 1.9e-3; a[i + 12] = a[i] / 2 and b[i + 12] = b[i] / 8, as x^(-1/3) scales). */
struct CbrtUnitTable
{
  alignas(64) static constexpr float a[32] = {
    0x1.9e06fap+2f, 0x1.8312fcp+2f, 0x1.6e051p+2f,  0x1.5ceabcp+2f, 0x1.489d18p+2f, 0x1.33389p+2f,  0x1.228294p+2f,
    0x1.14ef82p+2f, 0x1.04d22p+2f,  0x1.e7aedp+1f,  0x1.cd27fp+1f,  0x1.b79b9ap+1f, 0x1.9e06fap+1f, 0x1.8312fcp+1f,
    0x1.6e051p+1f,  0x1.5ceabcp+1f, 0x1.489d18p+1f, 0x1.33389p+1f,  0x1.228294p+1f, 0x1.14ef82p+1f, 0x1.04d22p+1f,
    0x1.e7aedp+0f,  0x1.cd27fp+0f,  0x1.b79b9ap+0f, 0x1.9e06fap+0f, 0x1.8312fcp+0f, 0x1.6e051p+0f,  0x1.5ceabcp+0f,
    0x1.489d18p+0f, 0x1.33389p+0f,  0x1.228294p+0f, 0x1.14ef82p+0f
  };
  alignas(64) static constexpr float b[32] = { -0x1.706de4p+7f, -0x1.19b73ap+7f, -0x1.c2b924p+6f, -0x1.745348p+6f,
                                               -0x1.246c28p+6f, -0x1.bf3222p+5f, -0x1.65bd3ep+5f, -0x1.2783cap+5f,
                                               -0x1.d03118p+4f, -0x1.62f086p+4f, -0x1.1bf016p+4f, -0x1.d519bap+3f,
                                               -0x1.706de4p+3f, -0x1.19b73ap+3f, -0x1.c2b924p+2f, -0x1.745348p+2f,
                                               -0x1.246c28p+2f, -0x1.bf3222p+1f, -0x1.65bd3ep+1f, -0x1.2783cap+1f,
                                               -0x1.d03118p+0f, -0x1.62f086p+0f, -0x1.1bf016p+0f, -0x1.d519bap-1f,
                                               -0x1.706de4p-1f, -0x1.19b73ap-1f, -0x1.c2b924p-2f, -0x1.745348p-2f,
                                               -0x1.246c28p-2f, -0x1.bf3222p-3f, -0x1.65bd3ep-3f, -0x1.2783cap-3f };
};

/** Cube root of \a x in [2^-7, 2) (L*'s t from epsilon = 0.0089 up to white, 1, and beyond),
 * for the bounded L*u*v* path: the first guess of x^(-1/3) from CbrtUnitTable (one table
 * lookup pair and a multiply-add, error below 2e-3, so e = 1 - x y^3 is below 6e-3), then one
 * third-order step for the cube root c0 = x y^2: c0 (1 - e)^(-2/3) ~ c0 (1 + 2e/3 + 5e^2/9 +
 * 40e^3/81) with e = 1 - c0 y by one std::fma. Over every float of [epsilon, 2) the relative
 * error is below 9.8e-8 (under one ulp; tested), as FastCbrt's, in 10 operations instead of 16
 * (two of them table lookups: one permute each on AVX-512). For x in [0, 2^-7) or negative the
 * result is finite but not the cube root (callers use it only above epsilon); x >= 2 is not
 * supported. Every level gives the same bits. */
ITK_COLORVOLUME_ALWAYS_INLINE float
FastCbrtUnit(float x)
{
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  const unsigned int i = (bits >> 21) & 31u;
  const float y = std::fma(CbrtUnitTable::b[i], x, CbrtUnitTable::a[i]);
  const float c0 = (x * y) * y;
  const float e = std::fma(-c0, y, 1.0f);
  float p = std::fma(e, 40.0f / 81.0f, 5.0f / 9.0f);
  p = std::fma(e, p, 2.0f / 3.0f);
  return std::fma(c0 * p, e, c0);
}

/** Cube root of a positive double \a x with x in float's normal range: the float result refined
 * by one more Halley step in double (relative error below 1e-15). */
ITK_COLORVOLUME_ALWAYS_INLINE double
FastCbrt(double x)
{
  double y = static_cast<double>(FastCbrt(static_cast<float>(x)));
  const double y3 = y * y * y;
  y = y * (y3 + 2.0 * x) / (2.0 * y3 + x);
  return y;
}
/** log2((1 + s) / (1 - s)) = (2 / ln 2) atanh(s) for |s| <= 0.172 by its series to s^21 (the
 * first term left out is below 1e-17 of the sum): FastLog2's and FastLog2OnePlus's core. */
ITK_COLORVOLUME_ALWAYS_INLINE double
Log2AtanhSeries(double s)
{
  const double z = s * s;
  double p = 1.0 / 21.0;
  p = std::fma(p, z, 1.0 / 19.0);
  p = std::fma(p, z, 1.0 / 17.0);
  p = std::fma(p, z, 1.0 / 15.0);
  p = std::fma(p, z, 1.0 / 13.0);
  p = std::fma(p, z, 1.0 / 11.0);
  p = std::fma(p, z, 1.0 / 9.0);
  p = std::fma(p, z, 1.0 / 7.0);
  p = std::fma(p, z, 1.0 / 5.0);
  p = std::fma(p, z, 1.0 / 3.0);
  const double t = s * 2.8853900817779268; // 2 / ln 2
  return std::fma(t * z, p, t);
}

/** log2 of a positive, finite double \a x (subnormals included), as plain branch-free code that
 * vectorises: x = 2^k m with m in [sqrt(1/2), sqrt(2)) from x's bits, then
 * log2(m) = (2 / ln 2) atanh(s) with s = (m - 1) / (m + 1), |s| <= 0.172, by its series to s^21
 * (the first term left out is below 1e-17 of the sum). Relative error below 1e-15 (absolute
 * below 1e-15 near x = 1). For 0, negative, NaN or infinite x the result is finite but
 * meaningless: callers select around it. */
ITK_COLORVOLUME_ALWAYS_INLINE double
FastLog2(double x)
{
  // Subnormals: scaled into the normal range first.
  const bool subnormal = x < 0x1p-1022;
  x = subnormal ? x * 0x1p54 : x;
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  // bits + (bits of 1) - (bits of sqrt(1/2)): its exponent field is k + 1023.
  const uint64_t shifted = bits + 0x00095f619980c433ULL;
  const uint64_t kBits = (shifted >> 52) | 0x4330000000000000ULL; // 2^52 + k + 1023, exactly
  double kPlus;
  std::memcpy(&kPlus, &kBits, sizeof(kPlus));
  const double k = (kPlus - (0x1p52 + 1023.0)) - (subnormal ? 54.0 : 0.0);
  const uint64_t mBits = bits - (shifted & 0xfff0000000000000ULL) + 0x3ff0000000000000ULL;
  double m;
  std::memcpy(&m, &mBits, sizeof(m));
  const double s = (m - 1.0) / (m + 1.0); // m - 1 exact
  return Log2AtanhSeries(s) + k;
}

/** log2(1 + \a d) for d in [-0.29, 0.41] (1 + d in [sqrt(1/2), sqrt(2)]) from d itself, so that
 * it stays relatively accurate where 1 + d would round (a small opacity's log2(1 - alpha)):
 * s = d / (2 + d) and FastLog2's series. Relative error below 1e-15. Plain branch-free code. */
ITK_COLORVOLUME_ALWAYS_INLINE double
FastLog2OnePlus(double d)
{
  return Log2AtanhSeries(d / (2.0 + d));
}

/** (2^\a f - 1) / \a f for |f| <= 1/2 by the Taylor series of 2^f to f^13 (the first term left out
 * is below 2e-16 of the sum): FastExp2's core, and 2^f - 1 = f Exp2MinusOneOver(f) without the
 * cancellation of 2^f - 1 near 0. */
ITK_COLORVOLUME_ALWAYS_INLINE double
Exp2MinusOneOver(double f)
{
  // (ln 2)^k / k!, k = 13 ... 1
  double p = 1.3691488853904124e-12;
  p = std::fma(p, f, 2.5678435993488203e-11);
  p = std::fma(p, f, 4.4455382718708114e-10);
  p = std::fma(p, f, 7.0549116208011233e-09);
  p = std::fma(p, f, 1.0178086009239699e-07);
  p = std::fma(p, f, 1.3215486790144309e-06);
  p = std::fma(p, f, 1.5252733804059841e-05);
  p = std::fma(p, f, 1.5403530393381609e-04);
  p = std::fma(p, f, 1.3333558146428443e-03);
  p = std::fma(p, f, 9.6181291076284772e-03);
  p = std::fma(p, f, 5.5504108664821580e-02);
  p = std::fma(p, f, 2.4022650695910071e-01);
  return std::fma(p, f, 6.9314718055994531e-01);
}

/** 2^\a y for finite y, as plain branch-free code that vectorises: y = n + f with n the nearest
 * integer (f in [-1/2, 1/2]), 2^f = 1 + f Exp2MinusOneOver(f), times 2^n from n's bits. y is clamped to [-1022, 1023]
 * first, so the result is a normal double: 2^-1022 stands for every smaller value (0 once rounded to float). Relative
 * error below 3e-16. */
ITK_COLORVOLUME_ALWAYS_INLINE double
FastExp2(double y)
{
  y = y < -1022.0 ? -1022.0 : (y > 1023.0 ? 1023.0 : y);
  constexpr double round = 0x1.8p52; // y + 1.5 * 2^52 rounds y to an integer, held in the low bits
  const double shifted = y + round;
  const double n = shifted - round;
  const double f = y - n;
  uint64_t bits;
  std::memcpy(&bits, &shifted, sizeof(bits));
  const uint64_t scaleBits = (bits + 1023ULL) << 52;
  double scale;
  std::memcpy(&scale, &scaleBits, sizeof(scale));
  return std::fma(Exp2MinusOneOver(f), f, 1.0) * scale;
}

/** x^e = 2^(e log2 x) for positive finite \a x and finite \a e with |e log2 x| <= 1022 (outside,
 * the result saturates at 2^-1022 or 2^1023), as plain branch-free code that vectorises (the
 * filters' std::pow was a call per value). Relative error below 1e-13 for |e log2 x| <= 150 (every
 * value a float can hold; FastLog2's error grows by |e log2 x|): rounded to float, as the filters
 * store it, it is the float nearest to the exact power except where that lies within 1e-13 of a
 * tie between two floats (then one ulp off: none in 2e7 random cases, tested). Every dispatch
 * level gives the same bits (std::fma is one correctly rounded operation on each). */
ITK_COLORVOLUME_ALWAYS_INLINE double
FastPow(double x, double e)
{
  return FastExp2(e * FastLog2(x));
}
} // end namespace ColorVolumeMath
} // end namespace itk

#endif
