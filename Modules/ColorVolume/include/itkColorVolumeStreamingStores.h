/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeStreamingStores_h
#define itkColorVolumeStreamingStores_h

#include "itkColorVolumeDispatch.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace itk
{
namespace ColorVolumeDetail
{
/** The output size (bytes, of the requested region) beyond which the filters write with streaming
 * stores: larger than the last-level cache of current CPUs. Below it, the output stays in the
 * cache for the filter after this one. */
constexpr size_t StreamingStoreBytes = size_t(32) << 20;

#if ITK_COLORVOLUME_DISPATCH
/** Copies \a bytes from \a source to \a destination, both at the same offset in a 64-byte line:
 * the whole lines of the destination with streaming stores, which write them without first
 * reading them from memory, the partial lines at its ends with normal stores (a line written by
 * both kinds of store makes both slow). A filter that
 * writes an output larger than the caches computes each line into a buffer that stays in the
 * first-level cache and copies it with this; it calls _mm_sfence() before its threads join. */
ITK_COLORVOLUME_TARGET_AVX512 inline void
StreamCopyAVX512(char * destination, const char * source, size_t bytes)
{
  // A destination that starts at a line has its first line written with normal stores as well:
  // rows streamed end to end are slower than rows with one normal line (docs/performance.md).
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
