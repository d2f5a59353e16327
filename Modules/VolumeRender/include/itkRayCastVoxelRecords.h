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
 * The records are kept with a key (the inputs' modification times and buffers, the region and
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

  /** The key of the records of \a region of \a color and \a opacity, with (8 channels) or without
   * (4) shading. */
  template <typename TColorImage, typename TOpacityImage>
  static Key
  MakeKey(const TColorImage * color, const TOpacityImage * opacity, const ImageRegion<3> & region, bool shading)
  {
    Key key;
    key.colorTime = color->GetMTime();
    key.opacityTime = opacity->GetMTime();
    key.colorBuffer = color->GetBufferPointer();
    key.opacityBuffer = opacity->GetBufferPointer();
    key.region = region;
    key.recordSize = shading ? 8u : 4u;
    return key;
  }

  /** Whether the records are complete and were built for \a key. */
  bool
  Holds(const Key & key) const
  {
    return m_Key == key && m_Key.recordSize != 0 && !(m_RecordSize == 4 ? m_Premultiplied.empty() : m_Halves.empty());
  }

  /** Sets the layout for the render region [lo, hi] (inclusive, index relative to the largest
   * region's start \a start) with or without shading; Build or the kept records then fill it. */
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
    }
  }

  /** Builds the records of the layout's region of \a color and \a opacity (their buffers hold it),
   * and \a emptySpace from them. \a physicalToIndex maps the opacity gradient to a physical normal. */
  template <typename TColorImage, typename TOpacityImage>
  void
  Build(const TColorImage * color,
        const TOpacityImage * opacity,
        const Key & key,
        const double physicalToIndex[3][3],
        MultiThreaderBase * threader,
        RayCastEmptySpaceMap & emptySpace);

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
    return m_Halves.data();
  }
  const float *
  GetPremultiplied() const
  {
    return m_Premultiplied.data();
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
  using Records16 = std::vector<uint16_t, ColorVolumeDetail::HugePageAllocator<uint16_t>>;

  /** The records' 16-bit stage: alpha and color quantised; \a records holds the padded grid. */
  template <typename TColorImage, typename TOpacityImage>
  void
  Quantize(const TColorImage * color, const TOpacityImage * opacity, MultiThreaderBase * threader, uint16_t * out);
  /** The color scale of float color: its largest finite component, at least 1. */
  template <typename TColorImage>
  float
  FloatColorScale(const TColorImage * color, MultiThreaderBase * threader) const;
  /** The 16-bit stage's gradient channels: half central differences of the zero-padded opacity. */
  void
  AddGradients(MultiThreaderBase * threader, uint16_t * out) const;
  /** The 16-bit stage as half floats, in place (shading). */
  void
  PackHalves(const double physicalToIndex[3][3], MultiThreaderBase * threader, uint16_t * out) const;
  /** The 16-bit stage as float records (no shading). */
  void
  PackPremultiplied(const uint16_t * in, MultiThreaderBase * threader);

  Key m_Key{};
  unsigned int m_RecordSize{ 4 };
  IndexValueType m_Start[3]{}; // the largest region's first index
  long m_Lo[3]{};
  long m_Size[3]{};
  long m_Padded[3]{};
  float m_ColorScale{ 1.0f };
  Records16 m_Halves;
  std::vector<float, ColorVolumeDetail::HugePageAllocator<float>> m_Premultiplied;
};
} // namespace RayCastDetail
} // end namespace itk

#include "itkRayCastVoxelRecords.hxx"

#endif
