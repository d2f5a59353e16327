/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeMath_h
#define itkColorVolumeMath_h

#include "itkMacro.h"
#include "itkImportImageContainer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <sstream>
#include <vector>
#if defined(__linux__)
#  include <sys/mman.h>
#endif

/** Runtime dispatch of the vectorisable kernels (x86-64 with GCC or Clang): each kernel body is
 * compiled three times, for the x86-64 baseline (SSE2), for AVX2 + FMA and for AVX-512, and the
 * best level the CPU supports is chosen at run time, so a binary built for the baseline still
 * uses the machine's vector width. Define ITK_COLORVOLUME_NO_DISPATCH to build the baseline only. */
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__)) &&                         \
  !defined(ITK_COLORVOLUME_NO_DISPATCH)
#  define ITK_COLORVOLUME_DISPATCH 1
#  include <cpuid.h>
#  include <immintrin.h>
#  define ITK_COLORVOLUME_ALWAYS_INLINE inline __attribute__((always_inline))
#  define ITK_COLORVOLUME_TARGET_AVX2 __attribute__((target("avx2,fma")))
#  define ITK_COLORVOLUME_TARGET_AVX512 __attribute__((target("avx512f,avx512vl,avx512bw,avx512dq,avx2,fma")))
#  define ITK_COLORVOLUME_TARGET_AVX512VBMI                                                                            \
    __attribute__((target("avx512f,avx512vl,avx512bw,avx512dq,avx512vbmi,avx2,fma")))
#else
#  define ITK_COLORVOLUME_DISPATCH 0
#  define ITK_COLORVOLUME_ALWAYS_INLINE inline
#  define ITK_COLORVOLUME_TARGET_AVX2
#  define ITK_COLORVOLUME_TARGET_AVX512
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
/** Small numerical kernels shared by the ColorVolume filters. They are written as plain
 * branch-free code so that loops calling them vectorise.
 * \ingroup ColorVolume
 */
namespace ColorVolumeMath
{
/** CIE constants, exactly: epsilon = (6/29)^3, kappa = (29/3)^3. */
constexpr double CIEEpsilon = 216.0 / 24389.0;
constexpr double CIEKappa = 24389.0 / 27.0;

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
 * the levels). The results of the levels agree to rounding (FMA contraction may differ). */
inline void
SetInstructionSetLimit(InstructionSet limit)
{
  Detail::InstructionSetLimit().store(static_cast<int>(limit), std::memory_order_relaxed);
}

namespace Detail
{
inline std::atomic<bool> &
AVX512VBMIAllowed()
{
  static std::atomic<bool> allowed{ true };
  return allowed;
}
} // namespace Detail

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

/** Cube root of a positive, normal float \a x, without a division. A bit-level first guess of
 * x^(-1/3) (x's bits, as an integer, divided by 3 through a float multiply so that it vectorises
 * with plain SSE2; relative error below 3.5 %, so e = 1 - x y^3 is below 0.11) is refined by one
 * second-order step for the inverse cube root, y <- y (1 - e)^(-1/3) ~ y (1 + e/3 + 2 e^2/9)
 * (e becomes about 0.5 e^3, below 7e-4), and the cube root c0 = x y^2 by one second-order step of
 * its own, c0 (1 - e)^(-2/3) ~ c0 (1 + 2 e/3 + 5 e^2/9) with e = 1 - c0 y, which also removes
 * two thirds of c0's rounding. Every e is formed by one fused multiply-add (std::fma), so it is
 * nearly exact. Over every float in [epsilon, FLT_MAX] the relative error is below 1e-7 (under
 * one ulp; checked against the double cube root on every float of that range, and
 * Testing/Benchmarks measures it against libm). 16 operations, no division, a chain of 15: the
 * three Newton steps before (no FMA) took 24 operations for 2.5e-7.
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
 * error is below 9.8e-8 (under one ulp; exhaustive check in the tests), as FastCbrt's, in 10
 * operations instead of 16 (two of them table lookups: one permute each on AVX-512). For x in
 * [0, 2^-7) or negative the result is finite but not the cube root (callers use it only above
 * epsilon); x >= 2 is not supported. Every level gives the same bits. */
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

} // end namespace ColorVolumeMath

/** Helpers shared by the ColorVolume neighbourhood filters. \ingroup ColorVolume */
namespace ColorVolumeDetail
{
/** Throws when \a filter's input is empty (a zero-size axis): there is nothing to compute, and ITK
 * would otherwise return an empty image silently. Called from each filter's
 * GenerateInputRequestedRegion, i.e. at Update(). (An empty *requested* region of a non-empty
 * input is not an error: ITK's ImageBase::UpdateOutputData skips it by design, so that a filter
 * may leave one of its inputs un-updated; such a request never reaches the filter.) */
template <typename TFilter>
void
VerifyInputNotEmpty(const TFilter * filter)
{
  const auto * input = filter->GetInput();
  if (input && input->GetLargestPossibleRegion().GetNumberOfPixels() == 0)
  {
    std::ostringstream message;
    message << "ITK ERROR: " << filter->GetNameOfClass() << "(" << filter << "): the input is empty (size "
            << input->GetLargestPossibleRegion().GetSize() << ")";
    throw ExceptionObject(__FILE__, __LINE__, message.str(), ITK_LOCATION);
  }
}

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

/** A block of \a bytes for a filter's large buffers, to be freed with std::free: at a 64-byte line,
 * and from 2 MiB on at a 2 MiB page marked for transparent huge pages (madvise(MADV_HUGEPAGE),
 * which the default THP setting "madvise" honours). Null when out of memory. Shared by
 * AlignedImportImageContainer and HugePageAllocator. */
inline void *
AllocateLinesOrHugePages(size_t bytes) noexcept
{
  constexpr size_t Line = 64, HugePage = size_t(1) << 21;
  if (bytes > std::numeric_limits<size_t>::max() - HugePage)
  {
    return nullptr;
  }
  bytes = std::max<size_t>(bytes, 1);
  const size_t alignment = bytes >= HugePage ? HugePage : Line;
  const size_t rounded = (bytes + alignment - 1) / alignment * alignment;
  void * p = std::aligned_alloc(alignment, rounded);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (p != nullptr && alignment == HugePage)
  {
    madvise(p, rounded, MADV_HUGEPAGE); // advice only: without THP the pages are 4 KB
  }
#endif
  return p;
}

/** An image pixel container whose own allocations start at a 64-byte line, and those of 2 MiB or
 * more at a 2 MiB page marked for transparent huge pages (as HugePageAllocator's). operator new[]
 * (ImportImageContainer's) returns blocks 16 bytes past a line, so every 64-byte vector store of a
 * kernel spans two lines: the L*u*v* kernel took 1.04x the time on such a buffer. Pointers given
 * by SetImportPointer are freed as ImportImageContainer frees them (delete[], when the container
 * manages them). OutputBufferRecycler gives one to each output it allocates. */
template <typename TElementIdentifier, typename TElement>
class AlignedImportImageContainer : public ImportImageContainer<TElementIdentifier, TElement>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(AlignedImportImageContainer);

  using Self = AlignedImportImageContainer;
  using Superclass = ImportImageContainer<TElementIdentifier, TElement>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  using ElementIdentifier = TElementIdentifier;

  itkNewMacro(Self);
  itkTypeMacro(AlignedImportImageContainer, ImportImageContainer);

protected:
  AlignedImportImageContainer() = default;

  /** Frees this class's block before ImportImageContainer's destructor runs (its call to
   * DeallocateManagedMemory would not reach this class's). */
  ~AlignedImportImageContainer() override { this->DeallocateManagedMemory(); }

  TElement *
  AllocateElements(ElementIdentifier size, bool UseDefaultConstructor = false) const override
  {
    const size_t count = static_cast<size_t>(size);
    void * p = count <= std::numeric_limits<size_t>::max() / sizeof(TElement)
                 ? AllocateLinesOrHugePages(count * sizeof(TElement))
                 : nullptr;
    if (p == nullptr)
    {
      // As ImportImageContainer: no message built when out of memory.
      throw MemoryAllocationError(__FILE__, __LINE__, "Failed to allocate memory for image.", ITK_LOCATION);
    }
    TElement * data = static_cast<TElement *>(p);
    if (UseDefaultConstructor)
    {
      std::uninitialized_value_construct_n(data, count); // POD types initialised to 0
    }
    else
    {
      std::uninitialized_default_construct_n(data, count);
    }
    m_Owned.emplace_back(data, count);
    return data;
  }

  void
  DeallocateManagedMemory() override
  {
    TElement * p = this->GetImportPointer();
    const auto owned = std::find_if(
      m_Owned.begin(), m_Owned.end(), [p](const std::pair<TElement *, size_t> & b) { return b.first == p; });
    if (p == nullptr || owned == m_Owned.end())
    {
      Superclass::DeallocateManagedMemory();
      return;
    }
    if (this->GetContainerManageMemory())
    {
      std::destroy_n(p, owned->second);
      std::free(p);
    }
    m_Owned.erase(owned);
    this->SetImportPointer(nullptr);
    this->SetCapacity(0);
    this->SetSize(0);
  }

private:
  /** The blocks this class allocated and not yet freed (at most two: Reserve allocates the new
   * one before it frees the old). */
  mutable std::vector<std::pair<TElement *, size_t>> m_Owned;
};

/** Recycles a filter's output buffer across updates. ITK's pipeline drops the output's pixel
 * container before every update (Image::Initialize, called from PrepareOutputs), so a re-executed
 * filter (a parameter changed, or the next piece of a streamed pipeline) writes into freshly
 * mapped memory: the page faults and the kernel's zeroing cost as much as a third of a fast
 * filter's time. A filter that owns an OutputBufferRecycler calls Allocate() from its
 * AllocateOutputs(); it hands the previous container back to the output when
 * - nobody else holds it (its reference count is the recycler's alone: not after the user kept
 *   the old image through DisconnectPipeline() or kept its container),
 * - it manages its own memory and holds at least the new region's pixels, but not more than twice
 *   as many (a small piece after a whole volume gets its own, smaller buffer), and
 * - neither the output's ReleaseDataFlag nor the global one is on (then the memory must go).
 * Otherwise it allocates as ImageSource does, into an AlignedImportImageContainer. The pixel values
 * are not initialised either way, as in ImageSource::AllocateOutputs. */
template <typename TImage>
class OutputBufferRecycler
{
public:
  void
  Allocate(TImage * output)
  {
    output->SetBufferedRegion(output->GetRequestedRegion());
    const bool release = output->GetReleaseDataFlag() || TImage::GetGlobalReleaseDataFlag();
    const auto pixels = output->GetBufferedRegion().GetNumberOfPixels();
    auto * old = m_Container.GetPointer();
    if (!release && old != nullptr && old != output->GetPixelContainer() && old->GetReferenceCount() == 1 &&
        old->GetContainerManageMemory() && old->Capacity() >= pixels && old->Capacity() / 2 <= pixels)
    {
      output->SetPixelContainer(old);
    }
    m_Container = nullptr; // a buffer not reused is freed before the new one is allocated
    if (output->GetPixelContainer() == nullptr || output->GetPixelContainer()->Capacity() < pixels)
    {
      // A fresh container (PrepareOutputs leaves the output an empty one): aligned allocation.
      output->SetPixelContainer(AlignedImportImageContainer<typename TImage::PixelContainer::ElementIdentifier,
                                                            typename TImage::PixelType>::New());
    }
    output->Allocate();
    if (!release)
    {
      m_Container = output->GetPixelContainer();
    }
  }

  /** The container kept for the next update (null when none). */
  const typename TImage::PixelContainer *
  GetKeptContainer() const
  {
    return m_Container.GetPointer();
  }

private:
  typename TImage::PixelContainerPointer m_Container;
};

/** An allocator for a filter's large internal buffers (the ray caster's voxel records): blocks of
 * 2 MiB or more are 2 MiB aligned and, on Linux, marked for transparent huge pages
 * (madvise(MADV_HUGEPAGE), which the default THP setting "madvise" honours). Records read across
 * slices touch a new 4 KB page at nearly every sample (a slice of 512^2 records is 4 MB), so TLB
 * misses and the first touch (3.5 s/GB in 4 KB faults on a VM, 0.08 s/GB in 2 MB ones) cost more
 * than the reads; glibc's hugetlb tunable does the same for every malloc block, but only when the
 * user's process sets it. Smaller blocks start at a 64-byte line (AllocateLinesOrHugePages). */
template <typename T>
struct HugePageAllocator
{
  using value_type = T;
  static constexpr std::size_t HugePage = std::size_t(1) << 21;

  HugePageAllocator() noexcept = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U> &) noexcept
  {}

  T *
  allocate(std::size_t n)
  {
    void * p =
      n <= std::numeric_limits<std::size_t>::max() / sizeof(T) ? AllocateLinesOrHugePages(n * sizeof(T)) : nullptr;
    if (p == nullptr)
    {
      throw std::bad_alloc();
    }
    return static_cast<T *>(p);
  }

  void
  deallocate(T * p, std::size_t) noexcept
  {
    std::free(p);
  }

  template <typename U>
  bool
  operator==(const HugePageAllocator<U> &) const noexcept
  {
    return true;
  }
  template <typename U>
  bool
  operator!=(const HugePageAllocator<U> &) const noexcept
  {
    return false;
  }
};
/** The output size (bytes, of the requested region) beyond which the filters write with streaming
 * stores: larger than this machine's caches (32 MB of third-level cache). Below it, the output
 * stays in the cache for the filter after this one. */
constexpr size_t StreamingStoreBytes = size_t(32) << 20;

#if ITK_COLORVOLUME_DISPATCH
/** Copies \a bytes from \a source to \a destination, both at the same offset in a 64-byte line:
 * the whole lines of the destination with streaming stores, which write them without first
 * reading them from memory, the partial lines at its ends with normal stores (a line written by
 * both kinds of store makes both slow: 22.7 against 14 ms for the gradient here). A filter that
 * writes an output larger than the caches computes each line into a buffer that stays in the
 * first-level cache and copies it with this; it calls _mm_sfence() before its threads join. */
ITK_COLORVOLUME_TARGET_AVX512 inline void
StreamCopyAVX512(char * destination, const char * source, size_t bytes)
{
  // A destination that starts at a line has its first line written with normal stores as well:
  // rows of the gradient's output that are whole lines streamed end to end (a 64-byte aligned
  // output, AlignedImportImageContainer) took 1.3x the time of rows that start and end in a
  // partial line; one normal line per row gives the same time again (interleaved A/B, one
  // thread, 256 x 256 x 128). Measured, not explained.
  size_t head = (64 - (reinterpret_cast<uintptr_t>(destination) & 63)) & 63;
  head = std::min(head == 0 ? size_t(64) : head, bytes);
  std::memcpy(destination, source, head);
  size_t i = head;
  for (; i + 64 <= bytes; i += 64)
  {
    _mm512_stream_ps(reinterpret_cast<float *>(destination + i),
                     _mm512_load_ps(reinterpret_cast<const float *>(source + i)));
  }
  std::memcpy(destination + i, source + i, bytes - i);
}

/** A line of \a n output pixels at \a out written with streaming stores (StreamCopyAVX512), in
 * chunks of up to Chunk + 64 pixels computed into a buffer that stays in the first-level cache:
 * compute(first, count, to) writes pixels [first, first + count) of the line from \a to. */
class StreamingLineWriter
{
public:
  static constexpr size_t Chunk = 1024;

  explicit StreamingLineWriter(size_t pixelBytes) : m_Lines(((Chunk + 64) * pixelBytes) / 64 + 2) {}

  template <typename TPixel, typename TCompute>
  void
  Write(TPixel * out, size_t n, TCompute && compute)
  {
    for (size_t first = 0; first < n;)
    {
      // The last chunk takes the rest up to Chunk + 64 pixels, so that none is shorter than 64.
      const size_t count = n - first <= Chunk + 64 ? n - first : Chunk;
      char * destination = reinterpret_cast<char *>(out + first);
      char * source = m_Lines.front().bytes + (reinterpret_cast<uintptr_t>(destination) & 63);
      compute(first, count, reinterpret_cast<TPixel *>(source));
      StreamCopyAVX512(destination, source, count * sizeof(TPixel));
      first += count;
    }
  }

private:
  struct alignas(64) CacheLine
  {
    char bytes[64];
  };
  std::vector<CacheLine> m_Lines;
};
#endif
} // end namespace ColorVolumeDetail
} // end namespace itk

#endif
