/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastVoxelRecords_h
#define itkRayCastVoxelRecords_h

#include "itkColorVolumeAllocators.h"
#include "itkImageRegion.h"
#include "itkIndex.h"
#include "itkMultiThreaderBase.h"
#include "itkProcessObject.h"
#include "itkRayCastEmptySpaceMap.h"
#include "itkRayCastHalfFloat.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

namespace itk
{
namespace RayCastDetail
{
/** Blocks of 16-bit records kept for reuse: the brick cache gives back the blocks of the bricks it
 * evicts, and a build its stage, so that the next brick's records go into memory already mapped
 * rather than into fresh pages the kernel must fault in and zero. Holds at most a byte limit, the
 * smallest blocks dropped first. Not thread-safe (the caster builds bricks from one thread). */
class RayCastRecordsPool
{
public:
  using Block = std::vector<uint16_t, ColorVolumeDetail::HugePageAllocator<uint16_t>>;

  /** A block of \a n channels, all 0: a kept one that holds n (and at most twice n), or a new one. */
  Block
  Take(size_t n)
  {
    size_t best = m_Blocks.size();
    for (size_t i = 0; i < m_Blocks.size(); ++i)
    {
      const size_t capacity = m_Blocks[i].capacity();
      if (capacity >= n && capacity / 2 <= n && (best == m_Blocks.size() || capacity < m_Blocks[best].capacity()))
      {
        best = i;
      }
    }
    Block block;
    if (best < m_Blocks.size())
    {
      block.swap(m_Blocks[best]);
      m_Blocks.erase(m_Blocks.begin() + std::ptrdiff_t(best));
      m_Bytes -= block.capacity() * sizeof(uint16_t);
    }
    block.assign(n, uint16_t(0));
    return block;
  }

  /** Keeps \a block for a later Take (or frees it, beyond the limit). */
  void
  Give(Block && block)
  {
    const size_t bytes = block.capacity() * sizeof(uint16_t);
    if (bytes == 0 || bytes > m_Limit)
    {
      Block().swap(block);
      return;
    }
    m_Blocks.emplace_back();
    m_Blocks.back().swap(block);
    m_Bytes += bytes;
    this->Trim();
  }

  /** The most bytes the pool keeps (default 64 MiB; 0 keeps none). */
  void
  SetLimit(size_t bytes)
  {
    m_Limit = bytes;
    this->Trim();
  }
  size_t
  GetBytes() const
  {
    return m_Bytes;
  }
  void
  Clear()
  {
    m_Blocks.clear();
    m_Bytes = 0;
  }

private:
  void
  Trim()
  {
    while (m_Bytes > m_Limit && !m_Blocks.empty())
    {
      const auto smallest = std::min_element(
        m_Blocks.begin(), m_Blocks.end(), [](const Block & a, const Block & b) { return a.capacity() < b.capacity(); });
      m_Bytes -= smallest->capacity() * sizeof(uint16_t);
      m_Blocks.erase(smallest);
    }
  }

  std::vector<Block> m_Blocks;
  size_t m_Bytes{ 0 };
  size_t m_Limit{ size_t(64) << 20 };
};

/** The voxel records a ray caster interpolates: the render region of the color and opacity
 * volumes, zero padded by PadLow below and PadHigh above along every axis so that trilinear
 * interpolation needs no bounds checks.
 *
 * The voxels are first quantised to 16 bits: alpha in 1/65535 (NaN and negatives transparent, so
 * an opacity below 2^-17 reads as 0), 8-bit color exactly as c * 257, other color in 1/65535 of
 * the color scale (1 for integer color; for float color its largest finite component, at least 1,
 * with negatives, NaN and Inf read as 0), and with shading the opacity's half central differences
 * along each index axis (offset by GradientOffset, truncated toward 0). The color is not
 * premultiplied there (its precision would fall with alpha); the records are then packed:
 * - with shading, as eight half floats times HalfScale (16 bytes): alpha, the alpha-weighted
 *   color, the physical unit normal (-(physical-to-index)^T g normalised, 0 where the gradient
 *   vanishes) and what alpha's half leaves (alpha is the sum of the first and last channels, to
 *   2^-22 instead of a half's 2^-11: Beer-Lambert needs it);
 * - without, as float alpha and alpha-weighted color (16 bytes).
 * Interpolation is then one conversion and one multiply-add per corner. Interpolating the grid's
 * central differences gives exactly the central difference of the interpolated opacity at
 * p +- one voxel (trilinear interpolation is linear, and a shift by one voxel keeps the weights);
 * so does interpolating their linear map to a physical normal.
 *
 * The records may hold a window of that padded grid (SetWindow): the records of the cells
 * [cellLo, cellHi) and their far corners, records cellLo ... cellHi along each axis, exactly the
 * values of the whole grid's records there (a brick, built from inputs whose buffers hold the
 * window and one voxel around it). Cells are always named by their index in the whole padded
 * grid; a window subtracts its first index.
 *
 * The records are kept with a key (the inputs' identities and modification times, the region and
 * the record kind), so that a new camera, lighting or sampling reuses them. Large blocks come from
 * ColorVolumeDetail::HugePageAllocator. */
class RayCastVoxelRecords
{
public:
  static constexpr long PadLow = 2;
  static constexpr long PadHigh = 3;
  /** Offset of the 16-bit records' gradient channels (an unsigned record holds a signed difference). */
  static constexpr int GradientOffset = 32768;

  /** What the records were built from. */
  struct Key
  {
    ModifiedTimeType colorTime{ 0 };
    ModifiedTimeType opacityTime{ 0 };
    const void * colorBuffer{ nullptr };
    const void * opacityBuffer{ nullptr };
    ImageRegion<3> region{};
    unsigned int recordSize{ 0 };

    bool
    operator==(const Key & other) const
    {
      return colorTime == other.colorTime && opacityTime == other.opacityTime && colorBuffer == other.colorBuffer &&
             opacityBuffer == other.opacityBuffer && region == other.region && recordSize == other.recordSize;
    }
  };

  /** The latest modification upstream of \a data that changes what it holds: of every process
   * object above it, and of every data object there that no process object makes (a user's
   * image). A data object a source makes is modified each time the source runs, for every region
   * pulled from it, and the pipeline time of what is made from it follows (ProcessObject counts
   * its inputs' own times): neither counts, or a bricked render, which pulls a region per brick,
   * would find every brick changed at the next frame. */
  static ModifiedTimeType
  UpstreamTime(const DataObject * data, unsigned int depth = 0)
  {
    const SmartPointer<ProcessObject> source = data->GetSource();
    if (!source)
    {
      return data->GetMTime();
    }
    ModifiedTimeType time = source->GetMTime();
    if (depth > 64) // a pipeline this deep (or a loop): its pipeline time, as before
    {
      return std::max(time, data->GetPipelineMTime());
    }
    for (const auto & input : source->GetInputs())
    {
      if (input)
      {
        time = std::max(time, UpstreamTime(input, depth + 1));
      }
    }
    return time;
  }

  /** The key of the records of \a region of \a color and \a opacity, with (8 channels) or without
   * (4) shading: an input made by a pipeline is named by its source and the time of the last change
   * upstream (UpstreamTime; its buffer changes with every region pulled from it), any other by its
   * buffer and modification time. */
  template <typename TColorImage, typename TOpacityImage>
  static Key
  MakeKey(const TColorImage * color, const TOpacityImage * opacity, const ImageRegion<3> & region, bool shading)
  {
    Key key;
    const auto identify = [](const DataObject * image, const void * buffer, ModifiedTimeType & time, const void *& id) {
      if (image->GetSource())
      {
        time = UpstreamTime(image);
        id = image->GetSource();
      }
      else
      {
        time = image->GetMTime();
        id = buffer;
      }
    };
    identify(color, color->GetBufferPointer(), key.colorTime, key.colorBuffer);
    identify(opacity, opacity->GetBufferPointer(), key.opacityTime, key.opacityBuffer);
    key.region = region;
    key.recordSize = shading ? 8u : 4u;
    return key;
  }

  /** Whether the records are complete and were built for \a key. */
  bool
  Holds(const Key & key) const
  {
    return m_Key == key && m_Key.recordSize != 0 &&
           (m_RecordSize == 4 ? m_PremultipliedData != nullptr : m_HalvesData != nullptr);
  }

  /** Sets the layout for the render region [lo, hi] (inclusive, index relative to the largest
   * region's start \a start) with or without shading, its window the whole padded grid; Build or
   * the kept records then fill it. */
  void
  SetLayout(const Index<3> & start, const long lo[3], const long hi[3], bool shading)
  {
    m_RecordSize = shading ? 8u : 4u;
    for (int k = 0; k < 3; ++k)
    {
      m_Start[k] = start[k];
      m_Lo[k] = lo[k];
      m_Size[k] = hi[k] - lo[k] + 1;
      m_Padded[k] = m_Size[k] + PadLow + PadHigh;
      m_CellLo[k] = 0;
      m_CellHi[k] = m_Padded[k] - 1;
      m_Window[k] = m_Padded[k];
    }
  }

  /** Restricts the records to the cells [cellLo, cellHi) of the padded grid (0 <= cellLo <
   * cellHi <= padded - 1 along each axis): records cellLo ... cellHi are kept. */
  void
  SetWindow(const long cellLo[3], const long cellHi[3])
  {
    for (int k = 0; k < 3; ++k)
    {
      m_CellLo[k] = cellLo[k];
      m_CellHi[k] = cellHi[k];
      m_Window[k] = cellHi[k] - cellLo[k] + 1;
    }
  }

  /** The region of the color image (index space) that Build reads: the window's voxels within
   * the render region, and the opacity's: one voxel more around (the gradients); false when the
   * window holds no voxel of the render region or of its one-voxel apron (its records are all 0). */
  bool
  InputRegions(ImageRegion<3> & colorRegion, ImageRegion<3> & opacityRegion) const
  {
    bool any = true;
    for (int k = 0; k < 3; ++k)
    {
      // Window records cellLo ... cellHi are region voxels cellLo - PadLow ... cellHi - PadLow.
      const long first = m_CellLo[k] - PadLow, last = m_CellHi[k] - PadLow;
      const long c0 = std::max(first, 0L), c1 = std::min(last, m_Size[k] - 1);
      const long o0 = std::max(first - 1, 0L), o1 = std::min(last + 1, m_Size[k] - 1);
      any = any && o0 <= o1;
      colorRegion.SetIndex(k, m_Start[k] + m_Lo[k] + c0);
      colorRegion.SetSize(k, c1 >= c0 ? SizeValueType(c1 - c0 + 1) : 0);
      opacityRegion.SetIndex(k, m_Start[k] + m_Lo[k] + o0);
      opacityRegion.SetSize(k, o1 >= o0 ? SizeValueType(o1 - o0 + 1) : 0);
    }
    return any;
  }

  /** Builds the window's records of \a color and \a opacity (their buffers hold InputRegions),
   * and the blocks of \a emptySpace whose cells lie in the window. \a physicalToIndex maps the
   * opacity gradient to a physical normal; \a colorScale is float color's scale (0: found from
   * the color's render region, which its buffer then holds); \a pool, when given, supplies the
   * blocks and takes back the stage. */
  template <typename TColorImage, typename TOpacityImage>
  void
  Build(const TColorImage * color,
        const TOpacityImage * opacity,
        const Key & key,
        const double physicalToIndex[3][3],
        MultiThreaderBase * threader,
        RayCastEmptySpaceMap & emptySpace,
        float colorScale = 0.0f,
        RayCastRecordsPool * pool = nullptr);

  /** Gives the records' blocks to \a pool (for the next brick) and holds none. */
  void
  ReleaseInto(RayCastRecordsPool & pool)
  {
    pool.Give(std::move(m_Halves));
    m_Halves = Records16();
    m_Premultiplied.clear();
    m_Premultiplied.shrink_to_fit();
    m_HalvesData = nullptr;
    m_PremultipliedData = nullptr;
    m_Key = Key{};
  }

  /** The records of a window whose opacity and its neighbours' is all 0: \a zeros (at least
   * the window's records, all zero bits), which the records then read without holding them. */
  void
  UseZeros(const void * zeros, const Key & key, float colorScale)
  {
    m_Halves.clear();
    m_Premultiplied.clear();
    m_HalvesData = static_cast<const uint16_t *>(zeros);
    m_PremultipliedData = static_cast<const float *>(zeros);
    m_ColorScale = colorScale > 0.0f ? colorScale : 1.0f;
    m_Key = key;
  }

  /** The float color scale of \a color's render region (its buffer holds it); 1 for integer color. */
  template <typename TColorImage>
  float
  FloatColorScale(const TColorImage * color, MultiThreaderBase * threader) const;

  /** The bytes the records hold in memory: their blocks' capacity as the allocator maps it
   * (ColorVolumeDetail::AllocatedBytes: whole huge pages). */
  size_t
  GetBytes() const
  {
    return ColorVolumeDetail::AllocatedBytes(m_Halves.capacity() * sizeof(uint16_t)) +
           ColorVolumeDetail::AllocatedBytes(m_Premultiplied.capacity() * sizeof(float));
  }
  /** The bytes of a window's records in memory (16 per record, in whole huge pages). */
  static size_t
  WindowBytes(const long cellLo[3], const long cellHi[3])
  {
    return ColorVolumeDetail::AllocatedBytes(size_t(cellHi[0] - cellLo[0] + 1) * size_t(cellHi[1] - cellLo[1] + 1) *
                                             size_t(cellHi[2] - cellLo[2] + 1) * 16u);
  }
  /** The window's cells, [GetCellLo(), GetCellHi()) in padded indices, and its records' grid. */
  const long *
  GetCellLo() const
  {
    return m_CellLo;
  }
  const long *
  GetCellHi() const
  {
    return m_CellHi;
  }
  const long *
  GetWindow() const
  {
    return m_Window;
  }
  /** Whether padded cell \a cell lies in the window. */
  ITK_COLORVOLUME_ALWAYS_INLINE bool
  Serves(const long cell[3]) const
  {
    return cell[0] >= m_CellLo[0] && cell[0] < m_CellHi[0] && cell[1] >= m_CellLo[1] && cell[1] < m_CellHi[1] &&
           cell[2] >= m_CellLo[2] && cell[2] < m_CellHi[2];
  }
  /** The offset (in 16-bit or float channels) of the record of padded index \a cell in the window. */
  ITK_COLORVOLUME_ALWAYS_INLINE size_t
  Offset(const long cell[3]) const
  {
    return ((size_t(cell[2] - m_CellLo[2]) * size_t(m_Window[1]) + size_t(cell[1] - m_CellLo[1])) *
              size_t(m_Window[0]) +
            size_t(cell[0] - m_CellLo[0])) *
           m_RecordSize;
  }

  unsigned int
  GetRecordSize() const
  {
    return m_RecordSize;
  }
  const long *
  GetPadded() const
  {
    return m_Padded;
  }
  /** Float color in record units is c / GetColorScale() (1 for integer color). */
  float
  GetColorScale() const
  {
    return m_ColorScale;
  }
  /** The half-float records (with shading) and the float records (without). */
  const uint16_t *
  GetHalves() const
  {
    return m_HalvesData;
  }
  const float *
  GetPremultiplied() const
  {
    return m_PremultipliedData;
  }

  /** Trilinear interpolation of the first \a VChannels channels at padded cell \a cell with
   * fractions \a f, in record units (with shading: alpha, the alpha-weighted color and the unit
   * normal, times HalfScale; without: alpha and the alpha-weighted color); true when the opacity is
   * positive. VChannels = 1 is the alpha of the half-float records (shadows). VF16C: the halves are
   * converted with F16C (only in code compiled for AVX2 or AVX-512), otherwise in portable code
   * (the same floats). */
  template <unsigned int VChannels, bool VF16C = false>
  ITK_COLORVOLUME_ALWAYS_INLINE bool
  InterpolateCell(const long cell[3], const float f[3], float out[VChannels]) const;

  /** InterpolateCell at continuous index \a p (relative to the largest region's start); 0 where
   * every corner is at least two voxels outside the render region (or p is NaN). */
  template <unsigned int VChannels>
  ITK_COLORVOLUME_ALWAYS_INLINE bool
  Interpolate(const double p[3], float out[VChannels]) const;

private:
  using Records16 = RayCastRecordsPool::Block;

  /** A box of the padded grid: first index and size. */
  struct Box
  {
    long lo[3];
    long size[3];
  };
  /** The records' 16-bit stage: alpha and color quantised, in box \a stage of the padded grid. */
  template <typename TColorImage, typename TOpacityImage>
  void
  Quantize(const TColorImage * color,
           const TOpacityImage * opacity,
           const Box & stage,
           MultiThreaderBase * threader,
           uint16_t * out);
  /** The 16-bit stage's gradient channels in the window: half central differences of the
   * zero-padded opacity (\a stage holds the window and one record around it in the grid). */
  void
  AddGradients(const Box & stage, MultiThreaderBase * threader, uint16_t * out) const;
  /** The 16-bit stage of the window as half floats, in place (shading). */
  void
  PackHalves(const double physicalToIndex[3][3], MultiThreaderBase * threader, uint16_t * out) const;
  /** PackHalves' work on one plane of records, for ColorVolumeMath::DispatchWithVectorKernel. */
  struct PackHalvesArgs
  {
    uint16_t * records;
    size_t count;
    float normalMatrix[3][3];
    float normalScale;
  };
  template <bool VF16C>
  struct PackHalvesKernel
  {
    static ITK_COLORVOLUME_ALWAYS_INLINE void
    Run(const PackHalvesArgs * args);
  };
  /** The 16-bit stage of the window as float records (no shading). */
  void
  PackPremultiplied(const uint16_t * in, MultiThreaderBase * threader);

  Key m_Key{};
  unsigned int m_RecordSize{ 4 };
  IndexValueType m_Start[3]{}; // the largest region's first index
  long m_Lo[3]{};
  long m_Size[3]{};
  long m_Padded[3]{};
  long m_CellLo[3]{};
  long m_CellHi[3]{};
  long m_Window[3]{};
  float m_ColorScale{ 1.0f };
  Records16 m_Halves;
  std::vector<float, ColorVolumeDetail::HugePageAllocator<float>> m_Premultiplied;
  // What the records read: the vectors' data, or a block of zeros (UseZeros).
  const uint16_t * m_HalvesData{ nullptr };
  const float * m_PremultipliedData{ nullptr };
};
} // namespace RayCastDetail
} // end namespace itk

#include "itkRayCastVoxelRecords.hxx"

#endif
