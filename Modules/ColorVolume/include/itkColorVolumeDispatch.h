/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeDispatch_h
#define itkColorVolumeDispatch_h

#include <atomic>

/** Runtime dispatch of the vectorisable kernels (x86-64 with GCC or Clang): each kernel body is
 * compiled three times, for the x86-64 baseline (SSE2), for AVX2 + FMA and for AVX-512, and the
 * best level the CPU supports is chosen at run time, so a binary built for the baseline still
 * uses the machine's vector width. Define ITK_COLORVOLUME_NO_DISPATCH to build the baseline only.
 * This header is the one place where levels are detected and chosen. */
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__)) &&                         \
  !defined(ITK_COLORVOLUME_NO_DISPATCH)
#  define ITK_COLORVOLUME_DISPATCH 1
#  include <cpuid.h>
#  include <immintrin.h>
#  define ITK_COLORVOLUME_ALWAYS_INLINE inline __attribute__((always_inline))
#  define ITK_COLORVOLUME_TARGET_AVX2 __attribute__((target("avx2,fma")))
#  define ITK_COLORVOLUME_TARGET_AVX512 __attribute__((target("avx512f,avx512vl,avx512bw,avx512dq,avx2,fma")))
#  define ITK_COLORVOLUME_TARGET_AVX512_WIDE                                                                           \
    __attribute__((target("avx512f,avx512vl,avx512bw,avx512dq,avx2,fma,prefer-vector-width=512")))
#  define ITK_COLORVOLUME_TARGET_AVX512VBMI                                                                            \
    __attribute__((target("avx512f,avx512vl,avx512bw,avx512dq,avx512vbmi,avx2,fma")))
#else
#  define ITK_COLORVOLUME_DISPATCH 0
#  define ITK_COLORVOLUME_ALWAYS_INLINE inline
#  define ITK_COLORVOLUME_TARGET_AVX2
#  define ITK_COLORVOLUME_TARGET_AVX512
#  define ITK_COLORVOLUME_TARGET_AVX512_WIDE
#  define ITK_COLORVOLUME_TARGET_AVX512VBMI
#endif

/** Put before a loop whose iterations are independent (no store of one iteration is read by
 * another): lets the vectoriser skip the run-time alias checks, of which GCC allows only 10 per
 * loop, so that a loop reading many lines still vectorises. */
#if defined(__clang__)
#  define ITK_COLORVOLUME_INDEPENDENT_ITERATIONS _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#  define ITK_COLORVOLUME_INDEPENDENT_ITERATIONS _Pragma("GCC ivdep")
#else
#  define ITK_COLORVOLUME_INDEPENDENT_ITERATIONS
#endif

namespace itk
{
namespace ColorVolumeMath
{
/** The instruction-set levels a dispatched kernel is compiled for. */
enum class InstructionSet : int
{
  Baseline = 0, ///< the target's baseline (SSE2 on x86-64)
  AVX2 = 1,     ///< AVX2 + FMA (+ F16C)
  AVX512 = 2    ///< AVX-512 F/VL/BW/DQ (+ F16C)
};

/** The best level this CPU supports (Baseline where dispatch is compiled out). */
inline InstructionSet
GetSupportedInstructionSet()
{
#if ITK_COLORVOLUME_DISPATCH
  static const InstructionSet supported = [] {
    __builtin_cpu_init();
    // F16C (half-float conversion, which the ray caster's records use) comes with every AVX2 CPU;
    // it is checked all the same (CPUID leaf 1, ECX bit 29; Clang's __builtin_cpu_supports does
    // not know "f16c").
    unsigned int eax = 0, ebx = 0, ecx = 0, edx = 0;
    const bool f16c = __get_cpuid(1, &eax, &ebx, &ecx, &edx) && (ecx & (1u << 29)) != 0;
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
        __builtin_cpu_supports("avx512dq") && f16c)
    {
      return InstructionSet::AVX512;
    }
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && f16c)
    {
      return InstructionSet::AVX2;
    }
    return InstructionSet::Baseline;
  }();
  return supported;
#else
  return InstructionSet::Baseline;
#endif
}

namespace Detail
{
inline std::atomic<int> &
InstructionSetLimit()
{
  static std::atomic<int> limit{ static_cast<int>(InstructionSet::AVX512) };
  return limit;
}

inline std::atomic<bool> &
AVX512VBMIAllowed()
{
  static std::atomic<bool> allowed{ true };
  return allowed;
}
} // namespace Detail

/** The level the dispatched kernels use: the supported one, capped by SetInstructionSetLimit. */
inline InstructionSet
GetInstructionSet()
{
  const int supported = static_cast<int>(GetSupportedInstructionSet());
  const int limit = Detail::InstructionSetLimit().load(std::memory_order_relaxed);
  return static_cast<InstructionSet>(supported < limit ? supported : limit);
}

/** Caps the level of every dispatched kernel (process-wide; for tests and benchmarks that compare
 * the levels). Every level gives the same bits, but for the documented cube root of the bounded
 * 8-bit L*u*v* path on AVX-512 (Functor::RGBToLuv). */
inline void
SetInstructionSetLimit(InstructionSet limit)
{
  Detail::InstructionSetLimit().store(static_cast<int>(limit), std::memory_order_relaxed);
}

/** Whether the kernels that have an AVX-512 VBMI (byte permute) variant use it: on the AVX-512
 * level, where the CPU has VBMI (CPUID leaf 7, ECX bit 1: Ice Lake, Zen 4 and later) and
 * SetAVX512VBMIAllowed has not turned it off. */
inline bool
UseAVX512VBMI()
{
#if ITK_COLORVOLUME_DISPATCH
  static const bool supported = [] {
    unsigned int eax = 0, ebx = 0, ecx = 0, edx = 0;
    return __get_cpuid_count(7, 0, &eax, &ebx, &ecx, &edx) && (ecx & (1u << 1)) != 0;
  }();
  return supported && GetInstructionSet() == InstructionSet::AVX512 &&
         Detail::AVX512VBMIAllowed().load(std::memory_order_relaxed);
#else
  return false;
#endif
}

/** Turns the VBMI variants off and on (process-wide; for tests and benchmarks that compare them
 * with the plain AVX-512 kernels). */
inline void
SetAVX512VBMIAllowed(bool allowed)
{
  Detail::AVX512VBMIAllowed().store(allowed, std::memory_order_relaxed);
}

inline const char *
InstructionSetName(InstructionSet level)
{
  switch (level)
  {
    case InstructionSet::AVX512:
      return "AVX-512";
    case InstructionSet::AVX2:
      return "AVX2";
    default:
      return "baseline";
  }
}

#if ITK_COLORVOLUME_DISPATCH
namespace Detail
{
template <typename TKernel, typename... TArgs>
ITK_COLORVOLUME_TARGET_AVX512 void
RunAVX512(TArgs... args)
{
  TKernel::Run(args...);
}
template <typename TKernel, typename... TArgs>
ITK_COLORVOLUME_TARGET_AVX512_WIDE void
RunAVX512Wide(TArgs... args)
{
  TKernel::Run(args...);
}
template <typename TKernel, typename... TArgs>
ITK_COLORVOLUME_TARGET_AVX2 void
RunAVX2(TArgs... args)
{
  TKernel::Run(args...);
}
} // namespace Detail
#endif

/** As Dispatch, but with TVectorKernel on the AVX2 and AVX-512 levels and TKernel on the baseline:
 * for a kernel that uses, in inline assembly, instructions those levels guarantee (F16C) and
 * the baseline lacks. */
template <typename TKernel, typename TVectorKernel, typename... TArgs>
inline void
DispatchWithVectorKernel(TArgs... args)
{
#if ITK_COLORVOLUME_DISPATCH
  switch (GetInstructionSet())
  {
    case InstructionSet::AVX512:
      Detail::RunAVX512<TVectorKernel>(args...);
      return;
    case InstructionSet::AVX2:
      Detail::RunAVX2<TVectorKernel>(args...);
      return;
    default:
      break;
  }
#endif
  TKernel::Run(args...);
}

/** Calls TKernel::Run(args...) compiled for GetInstructionSet(): the body of an
 * ITK_COLORVOLUME_ALWAYS_INLINE Run (and of the always-inline functions it calls) is compiled once
 * per level, in a function with that level's target attribute. Arguments are passed by value. */
template <typename TKernel, typename... TArgs>
inline void
Dispatch(TArgs... args)
{
  DispatchWithVectorKernel<TKernel, TKernel>(args...);
}

/** As Dispatch, but with 512-bit vectors on the AVX-512 level (the compiler's default there is
 * 256-bit): for kernels bound by arithmetic rather than memory, such as FastPow's. The same
 * operations, so the same bits. */
template <typename TKernel, typename... TArgs>
inline void
DispatchWide(TArgs... args)
{
#if ITK_COLORVOLUME_DISPATCH
  switch (GetInstructionSet())
  {
    case InstructionSet::AVX512:
      Detail::RunAVX512Wide<TKernel>(args...);
      return;
    case InstructionSet::AVX2:
      Detail::RunAVX2<TKernel>(args...);
      return;
    default:
      break;
  }
#endif
  TKernel::Run(args...);
}
} // end namespace ColorVolumeMath
} // end namespace itk

#endif
