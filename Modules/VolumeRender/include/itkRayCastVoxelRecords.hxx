/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastVoxelRecords_hxx
#define itkRayCastVoxelRecords_hxx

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
                           RayCastEmptySpaceMap & emptySpace)
{
  // Invalid until complete.
  m_Halves.clear();
  m_Premultiplied.clear();
  m_Key = Key{};

  const size_t records = size_t(m_Padded[0]) * size_t(m_Padded[1]) * size_t(m_Padded[2]);
  // An empty record (the padding) is alpha = color = 0, gradient 0.
  Records16 voxels(records * m_RecordSize, uint16_t(0));
  if (m_RecordSize == 8)
  {
    for (size_t i = 0; i < records; ++i)
    {
      voxels[8 * i + 4] = voxels[8 * i + 5] = voxels[8 * i + 6] = uint16_t(GradientOffset);
    }
  }
  this->Quantize(color, opacity, threader, voxels.data());
  if (m_RecordSize == 8)
  {
    this->AddGradients(threader, voxels.data());
  }
  emptySpace.Build(voxels.data(), m_Padded, PadLow, m_RecordSize, m_Size, threader);
  if (m_RecordSize == 8)
  {
    this->PackHalves(physicalToIndex, threader, voxels.data());
    m_Halves.swap(voxels);
  }
  else
  {
    this->PackPremultiplied(voxels.data(), threader);
  }
  m_Key = key;
}

template <typename TColorImage>
float
RayCastVoxelRecords::FloatColorScale(const TColorImage * color, MultiThreaderBase * threader) const
{
  using ColorPixelType = typename TColorImage::PixelType;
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
                              MultiThreaderBase * threader,
                              uint16_t * out)
{
  using ColorPixelType = typename TColorImage::PixelType;
  using ColorComponentType = typename ColorPixelType::ValueType;
  constexpr bool integerColor = std::is_integral<ColorComponentType>::value;
  m_ColorScale = 1.0f;
  if constexpr (!integerColor)
  {
    m_ColorScale = this->FloatColorScale(color, threader);
  }
  const float colorToUnit =
    integerColor ? 1.0f / float(std::numeric_limits<ColorComponentType>::max()) : 1.0f / m_ColorScale;
  const unsigned int R = m_RecordSize;
  const size_t px = size_t(m_Padded[0]), py = size_t(m_Padded[1]);
  // The records of the render region, slice by slice in parallel, from the inputs' buffers.
  threader->ParallelizeArray(
    0,
    SizeValueType(m_Size[2]),
    [&](SizeValueType z) {
      for (long y = 0; y < m_Size[1]; ++y)
      {
        const typename TColorImage::IndexType index = {
          { m_Start[0] + m_Lo[0], m_Start[1] + m_Lo[1] + y, m_Start[2] + m_Lo[2] + long(z) }
        };
        const ColorPixelType * c = color->GetBufferPointer() + color->ComputeOffset(index);
        const typename TOpacityImage::PixelType * o = opacity->GetBufferPointer() + opacity->ComputeOffset(index);
        uint16_t * r = out + ((size_t(long(z) + PadLow) * py + size_t(y + PadLow)) * px + size_t(PadLow)) * R;
        for (long x = 0; x < m_Size[0]; ++x, r += R)
        {
          float a = static_cast<float>(o[x]);
          a = (a > 0.0f) ? (a < 1.0f ? a : 1.0f) : 0.0f; // NaN and negatives: transparent
          r[0] = uint16_t(std::lround(a * 65535.0f));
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
RayCastVoxelRecords::AddGradients(MultiThreaderBase * threader, uint16_t * out) const
{
  // Nonzero only within one voxel of the render region: padded indices 1 ... size + 2; in units
  // of 1/65535, truncated toward 0.
  const size_t R = m_RecordSize;
  const size_t px = size_t(m_Padded[0]), py = size_t(m_Padded[1]);
  const size_t strideY = px * R, strideZ = px * py * R;
  const auto half = [](int d) { return uint16_t(GradientOffset + d / 2); };
  threader->ParallelizeArray(
    1,
    SizeValueType(m_Size[2] + 3),
    [&](SizeValueType z) {
      for (long y = 1; y <= m_Size[1] + 2; ++y)
      {
        uint16_t * r = out + (size_t(z) * py + size_t(y)) * px * R;
        for (long x = 1; x <= m_Size[0] + 2; ++x)
        {
          uint16_t * v = r + size_t(x) * R;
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
  const size_t px = size_t(m_Padded[0]), py = size_t(m_Padded[1]);
  threader->ParallelizeArray(
    0,
    SizeValueType(m_Padded[2]),
    [&](SizeValueType z) {
      const size_t first = size_t(z) * px * py, last = first + px * py;
      constexpr float unit = 1.0f / 65535.0f;
      for (size_t i = first; i < last; ++i)
      {
        uint16_t * r = out + 8 * i;
        const float g[3] = { float(int(r[4]) - GradientOffset) * unit,
                             float(int(r[5]) - GradientOffset) * unit,
                             float(int(r[6]) - GradientOffset) * unit };
        float n[3];
        for (int k = 0; k < 3; ++k)
        {
          n[k] = (normalMatrix[k][0] * g[0] + normalMatrix[k][1] * g[1] + normalMatrix[k][2] * g[2]) * normalScale;
        }
        // The unit normal (times HalfScale), or 0 where the gradient vanishes: the samples
        // interpolate unit normals (RayCastLighting).
        const float norm2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
        const float toUnit = norm2 > 0.0f ? HalfScale / std::sqrt(norm2) : 0.0f;
        for (int k = 0; k < 3; ++k)
        {
          n[k] *= toUnit;
        }
        const float a = float(r[0]) * unit;
        const uint16_t alphaHigh = FloatToHalf(a * HalfScale);
        const float values[7] = { a * (float(r[1]) * unit) * HalfScale,
                                  a * (float(r[2]) * unit) * HalfScale,
                                  a * (float(r[3]) * unit) * HalfScale,
                                  n[0],
                                  n[1],
                                  n[2],
                                  a * HalfScale - HalfToFloat(alphaHigh) }; // exact
        r[0] = alphaHigh;
        for (unsigned int k = 0; k < 7; ++k)
        {
          r[1 + k] = FloatToHalf(values[k]);
        }
      }
    },
    nullptr);
}

inline void
RayCastVoxelRecords::PackPremultiplied(const uint16_t * in, MultiThreaderBase * threader)
{
  const size_t px = size_t(m_Padded[0]), py = size_t(m_Padded[1]);
  std::vector<float, ColorVolumeDetail::HugePageAllocator<float>> premultiplied(px * py * size_t(m_Padded[2]) * 4);
  float * f = premultiplied.data();
  threader->ParallelizeArray(
    0,
    SizeValueType(m_Padded[2]),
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
  const size_t sy = size_t(m_Padded[0]) * R, sz = size_t(m_Padded[0]) * size_t(m_Padded[1]) * R;
  const size_t first = size_t(cell[2]) * sz + size_t(cell[1]) * sy + size_t(cell[0]) * R;
  const float gx = 1.0f - f[0], gy = 1.0f - f[1], gz = 1.0f - f[2];
  const float w[8] = { gx * gy * gz,   f[0] * gy * gz,   gx * f[1] * gz,   f[0] * f[1] * gz,
                       gx * gy * f[2], f[0] * gy * f[2], gx * f[1] * f[2], f[0] * f[1] * f[2] };
  const size_t offsets[8] = { 0, R, sy, sy + R, sz, sz + R, sz + sy, sz + sy + R };
  if constexpr (VChannels == 1)
  {
    // The half-float alpha of the shading records (shadows): its two parts.
    const uint16_t * base = m_Halves.data() + first;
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
    const float * fbase = m_Premultiplied.data() + first;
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
    const uint16_t * base = m_Halves.data() + first;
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
