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
 * opacity 0, so that a ray may skip it with output bit-identical to sampling it; and within each
 * block its 4^3 groups of 2^3 cells, one bit each, marked the same way (the 3^3 voxels a group
 * touches), for the part march's segments, which lie in at most 2^3 cells. A block is one 64-bit
 * word (bit 16 gz + 4 gy + gx for group (gx, gy, gz) of the block): 1/64 byte per voxel. Real
 * tissue needs the groups: of the head stack's segments in occupied blocks seen obliquely, 69 %
 * touch only transparent groups (the phantom's 36 %). */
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
    m_Groups.assign(size_t(m_Count[0] * m_Count[1] * m_Count[2]), 0);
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
            // Bit x of rows[z][y]: voxel (8 bx + x, 8 by + y, 8 bz + z) has opacity (0 beyond the region).
            uint16_t rows[9][9] = {};
            for (long z = 0; z <= 8 && 8 * long(bz) + z < sz; ++z)
            {
              for (long y = 0; y <= 8 && 8 * by + y < sy; ++y)
              {
                const uint16_t * r = records + ((size_t(8 * long(bz) + z + padLow - stageLo[2]) * size_t(py) +
                                                 size_t(8 * by + y + padLow - stageLo[1])) *
                                                  size_t(px) +
                                                size_t(8 * bx + padLow - stageLo[0])) *
                                                 recordSize;
                unsigned int mask = 0;
                for (long x = 0; x <= 8 && 8 * bx + x < sx; ++x)
                {
                  mask |= unsigned(r[size_t(x) * recordSize] != 0) << x;
                }
                rows[z][y] = uint16_t(mask);
              }
            }
            // Group (gx, gy, gz) touches voxels [2 g, 2 g + 2] along each axis.
            uint64_t groups = 0;
            for (int gz = 0; gz < 4; ++gz)
            {
              for (int gy = 0; gy < 4; ++gy)
              {
                unsigned int m = 0;
                for (int z = 2 * gz; z <= 2 * gz + 2; ++z)
                {
                  m |= unsigned(rows[z][2 * gy]) | unsigned(rows[z][2 * gy + 1]) | unsigned(rows[z][2 * gy + 2]);
                }
                for (int gx = 0; gx < 4; ++gx)
                {
                  groups |= uint64_t(((m >> (2 * gx)) & 7u) != 0) << (16 * gz + 4 * gy + gx);
                }
              }
            }
            m_Groups[size_t((long(bz) * m_Count[1] + by) * m_Count[0] + bx)] = groups;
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

  /** The render region's size in cells along \a axis. */
  long
  GetSize(int axis) const
  {
    return m_Size[axis];
  }

  /** Whether block \a b (block indices, each below GetCount) holds any opacity. */
  bool
  IsOccupied(const long b[3]) const
  {
    return m_Groups[size_t((b[2] * m_Count[1] + b[1]) * m_Count[0] + b[0])] != 0;
  }

  /** Whether the group of cells [2 g, 2 g + 2) (each cell index below GetSize) holds any opacity. */
  bool
  IsGroupOccupied(long gx, long gy, long gz) const
  {
    const uint64_t block = m_Groups[size_t(((gz >> 2) * m_Count[1] + (gy >> 2)) * m_Count[0] + (gx >> 2))];
    return ((block >> (16 * (gz & 3) + 4 * (gy & 3) + (gx & 3))) & 1u) != 0;
  }

private:
  long m_Size[3]{};
  long m_Count[3]{};
  std::vector<uint64_t> m_Groups;
};
} // namespace RayCastDetail
} // end namespace itk

#endif
