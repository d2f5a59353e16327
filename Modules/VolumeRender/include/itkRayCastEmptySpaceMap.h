/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastEmptySpaceMap_h
#define itkRayCastEmptySpaceMap_h

#include "itkMultiThreaderBase.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace itk
{
namespace RayCastDetail
{
/** Empty-space skipping: the render region in blocks of 8^3 cells, each marked empty when every
 * voxel it touches (its 8^3 voxels and the next one along each axis, the trilinear support) has
 * opacity 0, so that a ray may skip it with output bit-identical to sampling it. */
class RayCastEmptySpaceMap
{
public:
  static constexpr long BlockSize = 8;
  static constexpr int BlockShift = 3; // BlockSize = 2^BlockShift

  /** Sizes the map for a render region of \a size voxels, every block empty until built. */
  void
  Reset(const long size[3])
  {
    for (int k = 0; k < 3; ++k)
    {
      m_Size[k] = size[k];
      m_Count[k] = (size[k] + BlockSize - 1) / BlockSize;
    }
    m_Occupied.assign(size_t(m_Count[0] * m_Count[1] * m_Count[2]), 0);
  }

  /** Builds the blocks whose cells lie in the padded cells [cellLo, cellHi) from 16-bit voxel
   * records \a records (\a recordSize channels each, alpha first) of the box of the padded grid
   * (zero padded by \a padLow before each axis) at \a stageLo of \a stageSize records, which holds
   * those blocks and the next voxel along each axis. */
  void
  Build(const uint16_t * records,
        const long stageLo[3],
        const long stageSize[3],
        long padLow,
        unsigned int recordSize,
        const long cellLo[3],
        const long cellHi[3],
        MultiThreaderBase * threader)
  {
    const long sx = m_Size[0], sy = m_Size[1], sz = m_Size[2];
    const long px = stageSize[0], py = stageSize[1];
    long first[3], last[3]; // blocks [first, last)
    for (int k = 0; k < 3; ++k)
    {
      first[k] = (std::max(cellLo[k] - padLow, 0L) + BlockSize - 1) / BlockSize;
      last[k] = std::min(m_Count[k], (std::max(cellHi[k] - padLow, 0L) + BlockSize - 1) / BlockSize);
    }
    if (last[2] <= first[2])
    {
      return;
    }
    threader->ParallelizeArray(
      SizeValueType(first[2]),
      SizeValueType(last[2]),
      [&](SizeValueType bz) {
        for (long by = first[1]; by < last[1]; ++by)
        {
          for (long bx = first[0]; bx < last[0]; ++bx)
          {
            bool occupied = false;
            for (long z = 8 * long(bz); z <= std::min(8 * long(bz) + 8, sz - 1) && !occupied; ++z)
            {
              for (long y = 8 * by; y <= std::min(8 * by + 8, sy - 1) && !occupied; ++y)
              {
                const uint16_t * r =
                  records +
                  ((size_t(z + padLow - stageLo[2]) * size_t(py) + size_t(y + padLow - stageLo[1])) * size_t(px) +
                   size_t(padLow - stageLo[0])) *
                    recordSize;
                for (long x = 8 * bx; x <= std::min(8 * bx + 8, sx - 1); ++x)
                {
                  occupied = occupied || r[size_t(x) * recordSize] != 0;
                }
              }
            }
            m_Occupied[size_t((long(bz) * m_Count[1] + by) * m_Count[0] + bx)] = occupied ? 1 : 0;
          }
        }
      },
      nullptr);
  }

  /** The number of blocks along \a axis. */
  long
  GetCount(int axis) const
  {
    return m_Count[axis];
  }

  /** Whether block \a b (block indices, each below GetCount) holds any opacity. */
  bool
  IsOccupied(const long b[3]) const
  {
    return m_Occupied[size_t((b[2] * m_Count[1] + b[1]) * m_Count[0] + b[0])] != 0;
  }

private:
  long m_Size[3]{};
  long m_Count[3]{};
  std::vector<uint8_t> m_Occupied;
};
} // namespace RayCastDetail
} // end namespace itk

#endif
