/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastShadowAlpha_h
#define itkRayCastShadowAlpha_h

#include "itkColorVolumeAllocators.h"
#include "itkRayCastHalfFloat.h"
#include "itkRayCastVoxelRecords.h"

#include <algorithm>
#include <vector>

namespace itk
{
namespace RayCastDetail
{
/** The alpha that shadow rays read in a render in bricks: shadow rays cross the volume toward the
 * light, so they need every brick's alpha while the view rays need one brick at a time. Held for
 * the whole padded grid of the shading records, one float per record: the sum of the record's two
 * alpha halves (channels 0 and 7), which is what RayCastVoxelRecords::InterpolateCell<1> adds per
 * corner; Interpolate weights the corners with the same operations in the same order, so a shadow
 * ray reads the same bits as through the whole records (4 bytes per voxel instead of 16). Filled
 * brick by brick from the bricks' records (Add), kept with the records' key. */
class RayCastShadowAlpha
{
public:
  using Key = RayCastVoxelRecords::Key;

  /** The bytes held for a padded grid of \a padded records (in whole huge pages). */
  static size_t
  Bytes(const long padded[3])
  {
    return ColorVolumeDetail::AllocatedBytes(size_t(padded[0]) * size_t(padded[1]) * size_t(padded[2]) * sizeof(float));
  }

  /** Whether it holds the whole grid's alpha of the records with \a key. */
  bool
  Holds(const Key & key) const
  {
    return m_Complete && m_Key == key;
  }

  /** All zero for the grid of \a layout (render region [lo, lo + size) of its padded grid) with
   * \a key; Add then fills it brick by brick, and Complete marks it whole. */
  void
  Reset(const RayCastVoxelRecords & layout, const long lo[3], const Key & key)
  {
    m_Key = key;
    m_Complete = false;
    for (int k = 0; k < 3; ++k)
    {
      m_Lo[k] = lo[k];
      m_Padded[k] = layout.GetPadded()[k];
    }
    const size_t n = size_t(m_Padded[0]) * size_t(m_Padded[1]) * size_t(m_Padded[2]);
    m_Alpha.assign(n, 0.0f);
  }

  /** Copies the alpha of a brick's shading records (a window of the same layout); a brick of
   * zeros adds nothing. */
  void
  Add(const RayCastVoxelRecords & brick)
  {
    if (brick.GetBytes() == 0 || brick.GetRecordSize() != 8)
    {
      return;
    }
    const long * lo = brick.GetCellLo();
    const long * window = brick.GetWindow();
    const uint16_t * halves = brick.GetHalves();
    for (long z = 0; z < window[2]; ++z)
    {
      for (long y = 0; y < window[1]; ++y)
      {
        const uint16_t * in = halves + size_t((z * window[1] + y) * window[0]) * 8;
        float * out = m_Alpha.data() + this->Offset(lo[0], lo[1] + y, lo[2] + z);
        for (long x = 0; x < window[0]; ++x)
        {
          out[x] = HalfToFloat(in[8 * x]) + HalfToFloat(in[8 * x + 7]);
        }
      }
    }
  }

  /** Every brick added. */
  void
  Complete()
  {
    m_Complete = true;
  }

  /** Frees the grid. */
  void
  Release()
  {
    m_Alpha.clear();
    m_Alpha.shrink_to_fit();
    m_Complete = false;
    m_Key = Key{};
  }

  size_t
  GetBytes() const
  {
    return ColorVolumeDetail::AllocatedBytes(m_Alpha.capacity() * sizeof(float));
  }

  /** The alpha at continuous index \a p (relative to the largest region's start), as
   * RayCastVoxelRecords::Interpolate<1> gives it: 0 where every corner is at least two voxels
   * outside the render region (or p is NaN). */
  ITK_COLORVOLUME_ALWAYS_INLINE bool
  Interpolate(const double p[3], float out[1]) const
  {
    long cell[3];
    float f[3];
    for (int k = 0; k < 3; ++k)
    {
      const double q = p[k] - double(m_Lo[k] - RayCastVoxelRecords::PadLow); // padded coordinate
      if (!(q >= 0.0 && q < double(m_Padded[k] - 1)))
      {
        out[0] = 0.0f;
        return false;
      }
      cell[k] = static_cast<long>(q);
      f[k] = static_cast<float>(q - double(cell[k]));
    }
    const size_t sy = size_t(m_Padded[0]), sz = size_t(m_Padded[0]) * size_t(m_Padded[1]);
    const float gx = 1.0f - f[0], gy = 1.0f - f[1], gz = 1.0f - f[2];
    const float w[8] = { gx * gy * gz,   f[0] * gy * gz,   gx * f[1] * gz,   f[0] * f[1] * gz,
                         gx * gy * f[2], f[0] * gy * f[2], gx * f[1] * f[2], f[0] * f[1] * f[2] };
    const size_t offsets[8] = { 0, 1, sy, sy + 1, sz, sz + 1, sz + sy, sz + sy + 1 };
    const float * base = m_Alpha.data() + this->Offset(cell[0], cell[1], cell[2]);
    float a = 0.0f;
    for (int c = 0; c < 8; ++c)
    {
      a += w[c] * base[offsets[c]];
    }
    out[0] = a;
    return a > 0.0f;
  }

private:
  size_t
  Offset(long x, long y, long z) const
  {
    return (size_t(z) * size_t(m_Padded[1]) + size_t(y)) * size_t(m_Padded[0]) + size_t(x);
  }

  Key m_Key{};
  bool m_Complete{ false };
  long m_Lo[3]{};
  long m_Padded[3]{};
  std::vector<float, ColorVolumeDetail::HugePageAllocator<float>> m_Alpha;
};
} // namespace RayCastDetail
} // end namespace itk

#endif
