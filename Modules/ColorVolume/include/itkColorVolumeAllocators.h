/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeAllocators_h
#define itkColorVolumeAllocators_h

#include "itkImportImageContainer.h"
#include "itkMacro.h"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>
#if defined(__linux__)
#  include <sys/mman.h>
#endif

namespace itk
{
/** Helpers shared by the ColorVolume filters. \ingroup ColorVolume */
namespace ColorVolumeDetail
{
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

/** The bytes AllocateLinesOrHugePages makes resident for \a bytes once they are written: 64-byte
 * lines, or from 2 MiB on whole 2 MiB pages (a touched transparent huge page is resident whole),
 * so that a memory budget counts what a block really costs. */
inline size_t
AllocatedBytes(size_t bytes) noexcept
{
  constexpr size_t Line = 64, HugePage = size_t(1) << 21;
  if (bytes == 0)
  {
    return 0;
  }
  const size_t alignment = bytes >= HugePage ? HugePage : Line;
  return (bytes + alignment - 1) / alignment * alignment;
}

/** An image pixel container whose own allocations start at a 64-byte line, and those of 2 MiB or
 * more at a 2 MiB page marked for transparent huge pages (as HugePageAllocator's), so that a
 * kernel's 64-byte vector stores never span two lines (operator new[], ImportImageContainer's,
 * returns blocks 16 bytes past a line). Pointers given by SetImportPointer are freed as
 * ImportImageContainer frees them (delete[], when the container manages them).
 * OutputBufferRecycler gives one to each output it allocates. */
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
    else if constexpr (!(std::is_trivially_copyable<TElement>::value &&
                         std::is_trivially_destructible<TElement>::value))
    {
      std::uninitialized_default_construct_n(data, count);
    }
    // else: no constructor runs. The pixel types whose default constructor only zero-fills
    // (RGBPixel, RGBAPixel: Fill(0)) are trivially copyable and destructible, so the block holds
    // them without construction (implicit object creation), and Allocate(false) promises no
    // values. Running it would write every byte once more, through 4 KB page faults on a first
    // touch, which for the decoded slices and bricks of a stack cost more than decoding them.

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

/** An allocator for a filter's large internal buffers (the ray caster's voxel records): blocks of
 * 2 MiB or more are 2 MiB aligned and, on Linux, marked for transparent huge pages
 * (madvise(MADV_HUGEPAGE), which the default THP setting "madvise" honours): records read across
 * slices touch a new 4 KB page at nearly every sample, and huge pages make both those TLB misses
 * and the first touch of the block cheap (glibc's hugetlb tunable does the same for every malloc
 * block, but only when the user's process sets it). Smaller blocks start at a 64-byte line
 * (AllocateLinesOrHugePages). See docs/performance.md for the figures. */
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
} // end namespace ColorVolumeDetail
} // end namespace itk

#endif
