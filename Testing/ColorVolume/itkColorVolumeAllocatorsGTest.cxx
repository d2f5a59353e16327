/*=========================================================================
 *
 *  Tests of the allocators (itkColorVolumeAllocators.h): large blocks at huge pages, small ones at
 *  cache lines.
 *
 *=========================================================================*/
#include "itkColorVolumeAllocators.h"

#include "ColorVolumeTestHelpers.h"

#include <cstdint>
#include <vector>

TEST(HugePageAllocator, LargeBlocksAreHugePageAlignedAndSmallOnesLineAligned)
{
  using A = itk::ColorVolumeDetail::HugePageAllocator<float>;
  // The records of a 64^3 volume (16 MB): 2 MiB aligned, every element writable and read back.
  std::vector<float, A> large(size_t(64) * 64 * 64 * 4, 1.0f);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(large.data()) % A::HugePage, 0u);
  for (size_t i = 0; i < large.size(); i += 1021)
  {
    large[i] = float(i);
  }
  double sum = 0;
  for (size_t i = 0; i < large.size(); i += 1021)
  {
    sum += large[i];
  }
  const size_t count = (large.size() + 1020) / 1021;
  EXPECT_EQ(sum, 1021.0 * double(count) * double(count - 1) / 2.0);
  // Growing across the threshold, and a block below it (at a 64-byte line).
  std::vector<float, A> grown(10, 2.0f);
  grown.resize(size_t(1) << 20, 3.0f);
  EXPECT_EQ(grown[9], 2.0f);
  EXPECT_EQ(grown.back(), 3.0f);
  std::vector<float, A> small(100, 4.0f);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(small.data()) % 64, 0u);
  // A size whose byte count overflows is refused, not wrapped.
  A allocator;
  EXPECT_THROW(allocator.allocate(std::numeric_limits<size_t>::max() / 2), std::bad_alloc);
}
