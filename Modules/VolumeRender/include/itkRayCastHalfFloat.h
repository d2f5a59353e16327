/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastHalfFloat_h
#define itkRayCastHalfFloat_h

#include "itkRayCastMath.h"

#include <cstdint>
#include <cstring>

namespace itk
{
namespace RayCastDetail
{
/** The half-float voxel records hold values times 2^10, so that alpha and alpha-weighted color
 * down to 6e-8 stay normal halves (11 significant bits) and the largest (1024) stays far from the
 * half range (65504). */
constexpr float HalfScale = 1024.0f;

/** \a x (finite, |x| < 65520) as an IEEE binary16, rounded to nearest even, subnormals included
 * (branch-free, so that a loop over many values vectorises). */
inline uint16_t
FloatToHalf(float x)
{
  uint32_t f;
  std::memcpy(&f, &x, sizeof(f));
  const uint32_t sign = (f >> 16) & 0x8000u;
  f &= 0x7fffffffu;
  float magnitude;
  std::memcpy(&magnitude, &f, sizeof(f));
  // Below 2^-14 the half is subnormal: adding 0.5 leaves its 10-bit significand, rounded by the
  // float addition, in the low bits.
  const float shifted = magnitude + 0.5f;
  uint32_t shiftedBits;
  std::memcpy(&shiftedBits, &shifted, sizeof(shiftedBits));
  const uint32_t subnormal = shiftedBits - 0x3f000000u;
  // Otherwise rebias the exponent (127 -> 15) and round the 13 dropped bits to nearest even.
  const uint32_t normal = (f + 0xc8000fffu + ((f >> 13) & 1u)) >> 13;
  return static_cast<uint16_t>((f < 0x38800000u ? subnormal : normal) | sign);
}

/** The binary16 \a h as a float (exact; finite halves). */
inline float
HalfToFloat(uint16_t h)
{
  const uint32_t magnitude = uint32_t(h & 0x7fffu) << 13;
  float f;
  std::memcpy(&f, &magnitude, sizeof(f));
  f *= 0x1p112f; // the exponent rebiased, subnormal halves normalised exactly
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof(bits));
  bits |= uint32_t(h & 0x8000u) << 16;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}

/** Eight binary16 values at \a p as floats: one F16C instruction where VF16C (the caller is
 * compiled for AVX2 or AVX-512, which imply F16C: inline assembly, since the F16C intrinsics
 * cannot be inlined through the untargeted template code), otherwise the portable HalfToFloat
 * per lane. Both are exact, so every instruction set renders the same floats. */
template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
HalvesToFloats(const uint16_t * p, Float8 & v)
{
  using Half8 = uint16_t __attribute__((vector_size(16)));
  using UInt8 = uint32_t __attribute__((vector_size(32))); // unsigned: the sign shifts into bit 31
  Half8 h;
  std::memcpy(&h, p, sizeof(h));
#if ITK_COLORVOLUME_DISPATCH
  if constexpr (VF16C)
  {
#  if defined(__clang__)
    // Clang checks the operand sizes before inlining, in the untargeted template: two 128-bit
    // conversions of four halves each.
    using Float4 = float __attribute__((vector_size(16)));
    Float4 low, high;
    const Half8 upper = __builtin_shufflevector(h, h, 4, 5, 6, 7, 4, 5, 6, 7);
    __asm__("vcvtph2ps %1, %0" : "=x"(low) : "x"(h));
    __asm__("vcvtph2ps %1, %0" : "=x"(high) : "x"(upper));
    v = __builtin_shufflevector(low, high, 0, 1, 2, 3, 4, 5, 6, 7);
#  else
    __asm__("vcvtph2ps %1, %0" : "=x"(v) : "x"(h));
#  endif
    return;
  }
#endif
  const UInt8 i = __builtin_convertvector(h, UInt8);
  const UInt8 magnitude = (i & 0x7fffu) << 13;
  std::memcpy(&v, &magnitude, sizeof(v));
  v *= 0x1p112f;
  UInt8 bits;
  std::memcpy(&bits, &v, sizeof(bits));
  bits |= (i & 0x8000u) << 16;
  std::memcpy(&v, &bits, sizeof(v));
}
/** Eight floats at \a v as binary16 at \a p, rounded to nearest even: one F16C instruction where
 * VF16C (see HalvesToFloats), otherwise FloatToHalf per lane; the same bits for finite
 * |x| < 65520. */
template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
FloatsToHalves(const Float8 & v, uint16_t * p)
{
#if ITK_COLORVOLUME_DISPATCH && !defined(__clang__)
  if constexpr (VF16C)
  {
    using Half8 = uint16_t __attribute__((vector_size(16)));
    Half8 h;
    __asm__("vcvtps2ph $0, %1, %0" : "=x"(h) : "x"(v)); // imm 0: round to nearest even
    std::memcpy(p, &h, sizeof(h));
    return;
  }
#endif
  for (int c = 0; c < 8; ++c)
  {
    p[c] = FloatToHalf(v[c]);
  }
}
} // namespace RayCastDetail
} // end namespace itk

#endif
