/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastVoxelRecords_hxx
#define itkRayCastVoxelRecords_hxx

#include "itkColorVolumeDispatch.h"
#include "itkRayCastVoxelRecords.h"

namespace itk
{
namespace RayCastDetail
{
template <typename TColorImage, typename TOpacityImage>
void
RayCastVoxelRecords::Build(const TColorImage * color,
                           const TOpacityImage * opacity,
                           const Key & key,
                           const double physicalToIndex[3][3],
                           MultiThreaderBase * threader,
                           RayCastEmptySpaceMap & emptySpace,
                           float colorScale,
                           RayCastRecordsPool * pool)
{
  using ColorComponentType = typename TColorImage::PixelType::ValueType;
  // Invalid until complete.
  m_Halves.clear();
  m_Premultiplied.clear();
  m_HalvesData = nullptr;
  m_PremultipliedData = nullptr;
  m_Key = Key{};

  // The 16-bit stage: the window and one record around it (the gradients' neighbours).
  Box stage;
  bool whole = true;
  for (int k = 0; k < 3; ++k)
  {
    stage.lo[k] = std::max(m_CellLo[k] - 1, 0L);
    stage.size[k] = std::min(m_CellHi[k] + 1, m_Padded[k] - 1) - stage.lo[k] + 1;
    whole = whole && stage.lo[k] == m_CellLo[k] && stage.size[k] == m_Window[k];
  }
  m_ColorScale = 1.0f;
  if constexpr (!std::is_integral<ColorComponentType>::value)
  {
    m_ColorScale = colorScale > 0.0f ? colorScale : this->FloatColorScale(color, threader);
  }
  const size_t records = size_t(stage.size[0]) * size_t(stage.size[1]) * size_t(stage.size[2]);
  // An empty record (the padding) is alpha = color = 0, gradient 0.
  Records16 voxels = pool ? pool->Take(records * m_RecordSize) : Records16(records * m_RecordSize, uint16_t(0));
  if (m_RecordSize == 8)
  {
    for (size_t i = 0; i < records; ++i)
    {
      voxels[8 * i + 4] = voxels[8 * i + 5] = voxels[8 * i + 6] = uint16_t(GradientOffset);
    }
  }
  this->Quantize(color, opacity, stage, threader, voxels.data());
  if (m_RecordSize == 8)
  {
    this->AddGradients(stage, threader, voxels.data());
  }
  emptySpace.Build(voxels.data(), stage.lo, stage.size, PadLow, m_RecordSize, m_CellLo, m_CellHi, threader);
  if (!whole)
  {
    // The window's records out of the stage.
    const size_t R = m_RecordSize;
    const size_t windowChannels = size_t(m_Window[0]) * size_t(m_Window[1]) * size_t(m_Window[2]) * R;
    Records16 window = pool ? pool->Take(windowChannels) : Records16(windowChannels);
    for (long z = 0; z < m_Window[2]; ++z)
    {
      for (long y = 0; y < m_Window[1]; ++y)
      {
        const size_t from =
          ((size_t(z + m_CellLo[2] - stage.lo[2]) * size_t(stage.size[1]) + size_t(y + m_CellLo[1] - stage.lo[1])) *
             size_t(stage.size[0]) +
           size_t(m_CellLo[0] - stage.lo[0])) *
          R;
        const size_t to = (size_t(z) * size_t(m_Window[1]) + size_t(y)) * size_t(m_Window[0]) * R;
        std::memcpy(window.data() + to, voxels.data() + from, size_t(m_Window[0]) * R * sizeof(uint16_t));
      }
    }
    voxels.swap(window);
    if (pool)
    {
      pool->Give(std::move(window)); // the stage
    }
  }
  if (m_RecordSize == 8)
  {
    this->PackHalves(physicalToIndex, threader, voxels.data());
    m_Halves.swap(voxels);
  }
  else
  {
    this->PackPremultiplied(voxels.data(), threader);
    if (pool)
    {
      pool->Give(std::move(voxels));
    }
  }
  m_HalvesData = m_Halves.empty() ? nullptr : m_Halves.data();
  m_PremultipliedData = m_Premultiplied.empty() ? nullptr : m_Premultiplied.data();
  m_Key = key;
}

template <typename TColorImage>
float
RayCastVoxelRecords::FloatColorScale(const TColorImage * color, MultiThreaderBase * threader) const
{
  using ColorPixelType = typename TColorImage::PixelType;
  if constexpr (std::is_integral<typename ColorPixelType::ValueType>::value)
  {
    return 1.0f;
  }
  std::vector<float> rowMax(size_t(m_Size[2]), 1.0f);
  threader->ParallelizeArray(
    0,
    SizeValueType(m_Size[2]),
    [&](SizeValueType z) {
      float m = 1.0f;
      for (long y = 0; y < m_Size[1]; ++y)
      {
        const typename TColorImage::IndexType index = {
          { m_Start[0] + m_Lo[0], m_Start[1] + m_Lo[1] + y, m_Start[2] + m_Lo[2] + long(z) }
        };
        const ColorPixelType * c = color->GetBufferPointer() + color->ComputeOffset(index);
        for (long x = 0; x < m_Size[0]; ++x)
        {
          for (unsigned int k = 0; k < 3; ++k)
          {
            const float v = static_cast<float>(c[x][k]);
            m = (std::isfinite(v) && v > m) ? v : m;
          }
        }
      }
      rowMax[z] = m;
    },
    nullptr);
  return *std::max_element(rowMax.begin(), rowMax.end());
}

template <typename TColorImage, typename TOpacityImage>
void
RayCastVoxelRecords::Quantize(const TColorImage * color,
                              const TOpacityImage * opacity,
                              const Box & stage,
                              MultiThreaderBase * threader,
                              uint16_t * out)
{
  using ColorPixelType = typename TColorImage::PixelType;
  using ColorComponentType = typename ColorPixelType::ValueType;
  constexpr bool integerColor = std::is_integral<ColorComponentType>::value;
  const float colorToUnit =
    integerColor ? 1.0f / float(std::numeric_limits<ColorComponentType>::max()) : 1.0f / m_ColorScale;
  const unsigned int R = m_RecordSize;
  const size_t px = size_t(stage.size[0]), py = size_t(stage.size[1]);
  // The render region's voxels in the stage (region voxel v is padded index v + PadLow): their
  // opacity; their color only within the window (what InputRegions names: the stage's ring of
  // records around the window serves the gradients alone, and its color is never read back).
  long first[3], count[3], colorFirst[3], colorLast[3];
  for (int k = 0; k < 3; ++k)
  {
    first[k] = std::max(stage.lo[k] - PadLow, 0L);
    const long last = std::min(stage.lo[k] + stage.size[k] - 1 - PadLow, m_Size[k] - 1);
    count[k] = std::max(last - first[k] + 1, 0L);
    colorFirst[k] = std::max(m_CellLo[k] - PadLow, first[k]);
    colorLast[k] = std::min(m_CellHi[k] - PadLow, last);
  }
  if (count[0] == 0 || count[1] == 0 || count[2] == 0)
  {
    return;
  }
  // The records of the region's voxels in the stage, slice by slice in parallel, from the inputs'
  // buffers.
  threader->ParallelizeArray(
    0,
    SizeValueType(count[2]),
    [&](SizeValueType zz) {
      const long z = first[2] + long(zz);
      for (long y = first[1]; y < first[1] + count[1]; ++y)
      {
        const typename TOpacityImage::IndexType index = {
          { m_Start[0] + m_Lo[0] + first[0], m_Start[1] + m_Lo[1] + y, m_Start[2] + m_Lo[2] + z }
        };
        const typename TOpacityImage::PixelType * o = opacity->GetBufferPointer() + opacity->ComputeOffset(index);
        uint16_t * row = out + ((size_t(z + PadLow - stage.lo[2]) * py + size_t(y + PadLow - stage.lo[1])) * px +
                                size_t(first[0] + PadLow - stage.lo[0])) *
                                 R;
        uint16_t * r = row;
        for (long x = 0; x < count[0]; ++x, r += R)
        {
          float a = static_cast<float>(o[x]);
          a = (a > 0.0f) ? (a < 1.0f ? a : 1.0f) : 0.0f; // NaN and negatives: transparent
          r[0] = uint16_t(std::lround(a * 65535.0f));
        }
        if (y < colorFirst[1] || y > colorLast[1] || z < colorFirst[2] || z > colorLast[2] ||
            colorFirst[0] > colorLast[0])
        {
          continue;
        }
        const typename TColorImage::IndexType colorIndex = {
          { m_Start[0] + m_Lo[0] + colorFirst[0], m_Start[1] + m_Lo[1] + y, m_Start[2] + m_Lo[2] + z }
        };
        const ColorPixelType * c = color->GetBufferPointer() + color->ComputeOffset(colorIndex);
        r = row + size_t(colorFirst[0] - first[0]) * R;
        for (long x = 0; x <= colorLast[0] - colorFirst[0]; ++x, r += R)
        {
          for (unsigned int k = 0; k < 3; ++k)
          {
            if constexpr (integerColor && sizeof(ColorComponentType) == 1)
            {
              r[1 + k] = uint16_t(257u * unsigned(c[x][k])); // c / 255 exactly
            }
            else
            {
              const float raw = static_cast<float>(c[x][k]);
              float v = raw * colorToUnit;
              v = std::isfinite(raw) ? (v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f) : 0.0f; // NaN, Inf, negatives: 0
              r[1 + k] = uint16_t(std::lround(v * 65535.0f));
            }
          }
        }
      }
    },
    nullptr);
}

inline void
RayCastVoxelRecords::AddGradients(const Box & stage, MultiThreaderBase * threader, uint16_t * out) const
{
  // Nonzero only within one voxel of the render region: padded indices 1 ... size + 2; in units
  // of 1/65535, truncated toward 0. Those of the window, whose neighbours the stage holds.
  const size_t R = m_RecordSize;
  const size_t px = size_t(stage.size[0]), py = size_t(stage.size[1]);
  const size_t strideY = px * R, strideZ = px * py * R;
  const auto half = [](int d) { return uint16_t(GradientOffset + d / 2); };
  long first[3], last[3];
  for (int k = 0; k < 3; ++k)
  {
    first[k] = std::max(m_CellLo[k], 1L);
    last[k] = std::min(m_CellHi[k], m_Size[k] + 2);
  }
  if (last[2] < first[2])
  {
    return;
  }
  threader->ParallelizeArray(
    SizeValueType(first[2]),
    SizeValueType(last[2] + 1),
    [&](SizeValueType z) {
      for (long y = first[1]; y <= last[1]; ++y)
      {
        uint16_t * r = out + (size_t(long(z) - stage.lo[2]) * py + size_t(y - stage.lo[1])) * px * R;
        for (long x = first[0]; x <= last[0]; ++x)
        {
          uint16_t * v = r + size_t(x - stage.lo[0]) * R;
          v[4] = half(int(v[R]) - int(v[-long(R)]));
          v[5] = half(int(v[strideY]) - int(v[-long(strideY)]));
          v[6] = half(int(v[strideZ]) - int(v[-long(strideZ)]));
        }
      }
    },
    nullptr);
}

inline void
RayCastVoxelRecords::PackHalves(const double physicalToIndex[3][3], MultiThreaderBase * threader, uint16_t * out) const
{
  // The gradient becomes the normal in physical space, -(physical-to-index)^T g for the index
  // space half differences g (alpha per voxel), first scaled so that it stays finite in float at
  // any spacing (|normal| <= HalfScale / 2), then made a unit vector times HalfScale.
  float normalMatrix[3][3];
  double largestRow = 1.0;
  for (int r = 0; r < 3; ++r)
  {
    double row = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      normalMatrix[r][c] = static_cast<float>(-physicalToIndex[c][r]);
      row += std::abs(physicalToIndex[c][r]);
    }
    largestRow = std::max(largestRow, row);
  }
  const float normalScale = static_cast<float>(double(HalfScale) / largestRow); // |normal| <= HalfScale / 2
  PackHalvesArgs args;
  std::memcpy(args.normalMatrix, normalMatrix, sizeof(normalMatrix));
  args.normalScale = normalScale;
  const size_t px = size_t(m_Window[0]), py = size_t(m_Window[1]);
  args.count = px * py;
  threader->ParallelizeArray(
    0,
    SizeValueType(m_Window[2]),
    [&](SizeValueType z) {
      PackHalvesArgs plane = args;
      plane.records = out + 8 * size_t(z) * px * py;
      ColorVolumeMath::DispatchWithVectorKernel<PackHalvesKernel<false>, PackHalvesKernel<true>>(&plane);
    },
    nullptr);
}

template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
RayCastVoxelRecords::PackHalvesKernel<VF16C>::Run(const PackHalvesArgs * args)
{
  // One loop over the voxels, each read and rewritten in place, with no branch and no call, so
  // that it vectorises across voxels (the eight channels an interleaved group): the same
  // operations in the same order on every instruction set, and FloatToHalf gives the bits of
  // F16C's rounding (finite |x| < 65520), so every level packs the same halves.
  constexpr float unit = 1.0f / 65535.0f;
  const float m00 = args->normalMatrix[0][0], m01 = args->normalMatrix[0][1], m02 = args->normalMatrix[0][2];
  const float m10 = args->normalMatrix[1][0], m11 = args->normalMatrix[1][1], m12 = args->normalMatrix[1][2];
  const float m20 = args->normalMatrix[2][0], m21 = args->normalMatrix[2][1], m22 = args->normalMatrix[2][2];
  const float normalScale = args->normalScale;
  uint16_t * __restrict records = args->records;
  const size_t count = args->count;
  for (size_t i = 0; i < count; ++i)
  {
    uint16_t * r = records + 8 * i;
    const float g0 = float(int(r[4]) - GradientOffset) * unit;
    const float g1 = float(int(r[5]) - GradientOffset) * unit;
    const float g2 = float(int(r[6]) - GradientOffset) * unit;
    float n0 = (m00 * g0 + m01 * g1 + m02 * g2) * normalScale;
    float n1 = (m10 * g0 + m11 * g1 + m12 * g2) * normalScale;
    float n2 = (m20 * g0 + m21 * g1 + m22 * g2) * normalScale;
    // The unit normal (times HalfScale), or 0 where the gradient vanishes: the samples
    // interpolate unit normals (RayCastLighting).
    const float norm2 = n0 * n0 + n1 * n1 + n2 * n2;
    const float root = std::sqrt(norm2);
    const float toUnit = norm2 > 0.0f ? HalfScale / root : 0.0f;
    n0 *= toUnit;
    n1 *= toUnit;
    n2 *= toUnit;
    const float a = float(r[0]) * unit;
    const float scaled = a * HalfScale;
    const float high = HalfToFloat(FloatToHalf(scaled));
    // alpha's half, the alpha-weighted color, the normal, and what alpha's half leaves (exact).
    const float c1 = a * (float(r[1]) * unit) * HalfScale;
    const float c2 = a * (float(r[2]) * unit) * HalfScale;
    const float c3 = a * (float(r[3]) * unit) * HalfScale;
    r[0] = FloatToHalf(scaled);
    r[1] = FloatToHalf(c1);
    r[2] = FloatToHalf(c2);
    r[3] = FloatToHalf(c3);
    r[4] = FloatToHalf(n0);
    r[5] = FloatToHalf(n1);
    r[6] = FloatToHalf(n2);
    r[7] = FloatToHalf(scaled - high);
  }
}

inline void
RayCastVoxelRecords::PackPremultiplied(const uint16_t * in, MultiThreaderBase * threader)
{
  const size_t px = size_t(m_Window[0]), py = size_t(m_Window[1]);
  std::vector<float, ColorVolumeDetail::HugePageAllocator<float>> premultiplied(px * py * size_t(m_Window[2]) * 4);
  float * f = premultiplied.data();
  threader->ParallelizeArray(
    0,
    SizeValueType(m_Window[2]),
    [&](SizeValueType z) {
      const size_t first = size_t(z) * px * py, last = first + px * py;
      for (size_t i = first; i < last; ++i)
      {
        const float a = float(in[4 * i]) * (1.0f / 65535.0f);
        f[4 * i] = a;
        for (unsigned int k = 1; k < 4; ++k)
        {
          f[4 * i + k] = a * (float(in[4 * i + k]) * (1.0f / 65535.0f));
        }
      }
    },
    nullptr);
  m_Premultiplied.swap(premultiplied);
}

template <unsigned int VChannels, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
RayCastVoxelRecords::InterpolateCell(const long cell[3], const float f[3], float result[VChannels]) const
{
  static_assert(VChannels == 1 || VChannels == 4 || VChannels == 8, "1, 4 or 8 channels");
  using F4 = float __attribute__((vector_size(16)));
  using F8 = Float8;
  const size_t R = m_RecordSize;
  const size_t sy = size_t(m_Window[0]) * R, sz = size_t(m_Window[0]) * size_t(m_Window[1]) * R;
  const size_t first = this->Offset(cell);
  const float gx = 1.0f - f[0], gy = 1.0f - f[1], gz = 1.0f - f[2];
  const float w[8] = { gx * gy * gz,   f[0] * gy * gz,   gx * f[1] * gz,   f[0] * f[1] * gz,
                       gx * gy * f[2], f[0] * gy * f[2], gx * f[1] * f[2], f[0] * f[1] * f[2] };
  const size_t offsets[8] = { 0, R, sy, sy + R, sz, sz + R, sz + sy, sz + sy + R };
  if constexpr (VChannels == 1)
  {
    // The half-float alpha of the shading records (shadows): its two parts.
    const uint16_t * base = m_HalvesData + first;
    float a = 0.0f;
    for (int c = 0; c < 8; ++c)
    {
      a += w[c] * (HalfToFloat(base[offsets[c]]) + HalfToFloat(base[offsets[c] + 7]));
    }
    result[0] = a;
    return a > 0.0f;
  }
  else if constexpr (VChannels == 4)
  {
    // Float records: alpha and the alpha-weighted color. The two corners along x are adjacent
    // (32 bytes): one 8-float load per row, the four rows weighted by their (y, z) weights and
    // summed as a tree, then by (1 - fx, fx) and the halves added.
    const float * fbase = m_PremultipliedData + first;
    const float wyz[4] = { gy * gz, f[1] * gz, gy * f[2], f[1] * f[2] };
    F8 row[4];
    for (int j = 0; j < 4; ++j)
    {
      std::memcpy(&row[j], fbase + offsets[2 * j], sizeof(F8));
    }
    const F8 wx = { gx, gx, gx, gx, f[0], f[0], f[0], f[0] };
    const F8 sum = wx * ((wyz[0] * row[0] + wyz[1] * row[1]) + (wyz[2] * row[2] + wyz[3] * row[3]));
    const F4 acc = F4{ sum[0], sum[1], sum[2], sum[3] } + F4{ sum[4], sum[5], sum[6], sum[7] };
    std::memcpy(result, &acc, sizeof(acc));
    return acc[0] > 0.0f;
  }
  else
  {
    // Half-float records: alpha, the alpha-weighted color, the normal and the rest of alpha;
    // out: alpha (both parts), the alpha-weighted color, the normal.
    const uint16_t * base = m_HalvesData + first;
    F8 acc = { 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f };
    for (int c = 0; c < 8; ++c)
    {
      F8 v;
      HalvesToFloats<VF16C>(base + offsets[c], v);
      acc += w[c] * v;
    }
    acc[0] += acc[7];
    std::memcpy(result, &acc, sizeof(acc));
    return acc[0] > 0.0f;
  }
}

template <unsigned int VChannels>
ITK_COLORVOLUME_ALWAYS_INLINE bool
RayCastVoxelRecords::Interpolate(const double p[3], float result[VChannels]) const
{
  long cell[3];
  float f[3];
  for (int k = 0; k < 3; ++k)
  {
    const double q = p[k] - double(m_Lo[k] - PadLow); // padded coordinate
    if (!(q >= 0.0 && q < double(m_Padded[k] - 1)))
    {
      // Every corner is at least two voxels outside the render region (or p is NaN): all zero.
      for (unsigned int c = 0; c < VChannels; ++c)
      {
        result[c] = 0.0f;
      }
      return false;
    }
    cell[k] = static_cast<long>(q);
    f[k] = static_cast<float>(q - double(cell[k]));
  }
  return this->InterpolateCell<VChannels>(cell, f, result);
}
} // namespace RayCastDetail
} // end namespace itk

#endif
