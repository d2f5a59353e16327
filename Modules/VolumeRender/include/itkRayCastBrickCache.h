/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRayCastBrickCache_h
#define itkRayCastBrickCache_h

#include "itkRayCastEmptySpaceMap.h"
#include "itkRayCastVoxelRecords.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <list>
#include <memory>
#include <numeric>
#include <vector>

namespace itk
{
namespace RayCastDetail
{
/** The voxel records of a render region in bricks, kept within a memory budget.
 *
 * The padded record grid's cells are cut into bricks of BrickSize^3 cells (a multiple of the
 * empty-space blocks' 8, aligned with them): brick j along an axis serves the region's cells
 * [j S, (j + 1) S), the first one also the two padding cells below, the last one everything above
 * (so a brick size that does not divide the region gives a smaller last brick... or a larger one
 * by the padding). A brick's records are a window of the grid (RayCastVoxelRecords::SetWindow):
 * its cells and their far corners, exactly the values the whole grid holds there. BrickSize 0 is
 * one brick: the whole grid.
 *
 * Bricks are built by the caller (which pulls their input regions through the pipeline) and
 * inserted; the cache then evicts the least recently used ones while the records held exceed the
 * budget. A brick whose opacity is all 0 (background, or nothing) holds no records of its own: it
 * reads a shared block of zeros (Zeros()).
 *
 * VisibilityOrder gives the bricks in an order in which every ray of a camera meets them front
 * to back: lexicographic (z, y, x) by the distance, along each axis, from the eye's brick (the
 * eye of a perspective camera; an orthographic one's is at infinity behind the volume along its
 * direction). Along a ray each index coordinate moves monotonically away from the eye, so every
 * brick it enters comes later in that order than the one it leaves. */
class RayCastBrickCache
{
public:
  using Key = RayCastVoxelRecords::Key;

  /** Sets the bricks of the records \a layout (its SetLayout done) with \a brickSize cells (0:
   * one brick) and the budget in bytes; the bricks held are dropped (and \a emptySpace, the
   * render region's map whose blocks each brick builds, reset) when the key, the layout or the
   * brick size change. */
  void
  Configure(const RayCastVoxelRecords & layout,
            const Key & key,
            long brickSize,
            size_t budget,
            RayCastEmptySpaceMap & emptySpace)
  {
    bool same = key == m_Key && brickSize == m_BrickSize && layout.GetRecordSize() == m_Layout.GetRecordSize();
    for (int k = 0; k < 3; ++k)
    {
      same = same && layout.GetPadded()[k] == m_Layout.GetPadded()[k];
    }
    m_Budget = budget;
    m_Pool.SetLimit(budget / 16);
    if (!same)
    {
      this->Clear();
      m_Key = key;
      m_Layout = layout;
      m_BrickSize = brickSize;
      long size[3];
      for (int k = 0; k < 3; ++k)
      {
        size[k] = layout.GetPadded()[k] - RayCastVoxelRecords::PadLow - RayCastVoxelRecords::PadHigh;
        m_Count[k] = brickSize > 0 ? std::max(1L, (size[k] + brickSize - 1) / brickSize) : 1;
      }
      m_Bricks.resize(size_t(m_Count[0] * m_Count[1] * m_Count[2]));
      emptySpace.Reset(size);
      m_ColorScaleKnown = false;
    }
    this->Evict(0);
  }

  /** The blocks of evicted bricks, for the next builds (a sixteenth of the budget at most). */
  RayCastRecordsPool &
  GetPool()
  {
    return m_Pool;
  }

  /** Drops every brick. */
  void
  Clear()
  {
    m_Bricks.clear();
    m_Recent.clear();
    m_Bytes = 0;
    m_Key = Key{};
    m_BrickSize = -1;
  }

  long
  GetNumberOfBricks() const
  {
    return m_Count[0] * m_Count[1] * m_Count[2];
  }
  const long *
  GetCount() const
  {
    return m_Count;
  }

  /** The padded cells [lo, hi) of brick \a id. */
  void
  BrickCells(long id, long lo[3], long hi[3]) const
  {
    const long b[3] = { id % m_Count[0], (id / m_Count[0]) % m_Count[1], id / (m_Count[0] * m_Count[1]) };
    for (int k = 0; k < 3; ++k)
    {
      const long cellLimit = m_Layout.GetPadded()[k] - 1;
      lo[k] = b[k] == 0 ? 0 : RayCastVoxelRecords::PadLow + b[k] * m_BrickSize;
      hi[k] = b[k] == m_Count[k] - 1 ? cellLimit : RayCastVoxelRecords::PadLow + (b[k] + 1) * m_BrickSize;
    }
  }

  /** The bytes of the records of the largest brick (the first and the last along an axis may be
   * wider than the others: the padding). */
  size_t
  LargestBrickBytes() const
  {
    return LargestBrickBytes(m_Layout.GetPadded(), m_BrickSize);
  }
  /** The same for a padded grid of \a padded records in bricks of \a brickSize cells (0: one). */
  static size_t
  LargestBrickBytes(const long padded[3], long brickSize)
  {
    size_t bytes = 16;
    for (int k = 0; k < 3; ++k)
    {
      const long size = padded[k] - RayCastVoxelRecords::PadLow - RayCastVoxelRecords::PadHigh;
      const long count = brickSize > 0 ? std::max(1L, (size + brickSize - 1) / brickSize) : 1;
      long widest = 0;
      for (long b : { 0L, std::min(1L, count - 1), count - 1 })
      {
        const long lo = b == 0 ? 0 : RayCastVoxelRecords::PadLow + b * brickSize;
        const long hi = b == count - 1 ? padded[k] - 1 : RayCastVoxelRecords::PadLow + (b + 1) * brickSize;
        widest = std::max(widest, hi - lo + 1);
      }
      bytes *= size_t(widest);
    }
    return ColorVolumeDetail::AllocatedBytes(bytes); // in whole huge pages, as the records are held
  }

  /** Zeros for the records of any brick (an all-transparent brick reads them). */
  const void *
  Zeros()
  {
    const size_t floats = this->LargestBrickBytes() / sizeof(float);
    if (m_Zeros.size() < floats)
    {
      m_Zeros.assign(floats, 0.0f);
    }
    return m_Zeros.data();
  }

  /** The brick that serves padded cell \a cell (clamped into the grid). */
  long
  BrickOf(const long cell[3]) const
  {
    long b[3];
    for (int k = 0; k < 3; ++k)
    {
      b[k] = m_BrickSize > 0
               ? std::min(std::max((cell[k] - RayCastVoxelRecords::PadLow), 0L) / m_BrickSize, m_Count[k] - 1)
               : 0;
    }
    return (b[2] * m_Count[1] + b[1]) * m_Count[0] + b[0];
  }

  /** The bricks front to back for every ray: for a perspective camera whose eye lies at padded
   * coordinates \a eye, else for an orthographic one looking along index direction \a direction. */
  std::vector<long>
  VisibilityOrder(bool perspective, const double eye[3], const double direction[3]) const
  {
    // Per axis, the rank of each brick coordinate.
    std::vector<long> rank[3];
    for (int k = 0; k < 3; ++k)
    {
      rank[k].resize(size_t(m_Count[k]));
      double eyeBrick;
      if (perspective)
      {
        eyeBrick =
          m_BrickSize > 0 ? std::floor((eye[k] - double(RayCastVoxelRecords::PadLow)) / double(m_BrickSize)) : 0.0;
        eyeBrick = std::min(std::max(eyeBrick, -1.0), double(m_Count[k]));
      }
      else
      {
        eyeBrick = direction[k] < 0.0 ? double(m_Count[k]) : -1.0;
      }
      for (long b = 0; b < m_Count[k]; ++b)
      {
        rank[k][size_t(b)] = static_cast<long>(std::abs(double(b) - eyeBrick));
      }
    }
    std::vector<long> order(size_t(this->GetNumberOfBricks()));
    std::iota(order.begin(), order.end(), 0L);
    const auto key = [&](long id) {
      const long b[3] = { id % m_Count[0], (id / m_Count[0]) % m_Count[1], id / (m_Count[0] * m_Count[1]) };
      return std::array<long, 3>{ rank[2][size_t(b[2])], rank[1][size_t(b[1])], rank[0][size_t(b[0])] };
    };
    std::stable_sort(order.begin(), order.end(), [&](long a, long b) { return key(a) < key(b); });
    return order;
  }

  /** The records of brick \a id, or null when it is not held (it then counts as recently used). */
  const RayCastVoxelRecords *
  Find(long id)
  {
    Entry & entry = m_Bricks[size_t(id)];
    if (!entry.records)
    {
      return nullptr;
    }
    m_Recent.splice(m_Recent.begin(), m_Recent, entry.recent);
    return entry.records.get();
  }

  /** A brick's records to build: the layout with the brick's window. */
  std::unique_ptr<RayCastVoxelRecords>
  MakeBrick(long id) const
  {
    auto brick = std::make_unique<RayCastVoxelRecords>(m_Layout);
    long lo[3], hi[3];
    this->BrickCells(id, lo, hi);
    brick->SetWindow(lo, hi);
    return brick;
  }

  /** Holds \a records as brick \a id (built by the caller, or empty: all zero), evicting bricks
   * while the records held exceed the budget (never the one inserted; see Evict). */
  const RayCastVoxelRecords *
  Insert(long id, std::unique_ptr<RayCastVoxelRecords> records)
  {
    Entry & entry = m_Bricks[size_t(id)];
    if (entry.records)
    {
      m_Bytes -= entry.records->GetBytes();
      m_Recent.erase(entry.recent);
      entry.records->ReleaseInto(m_Pool);
    }
    entry.records = std::move(records);
    m_Bytes += entry.records->GetBytes();
    m_Recent.push_front(id);
    entry.recent = m_Recent.begin();
    ++m_Builds;
    this->Evict(1);
    m_PeakBytes = std::max(m_PeakBytes, m_Bytes);
    return entry.records.get();
  }

  /** Float color's scale for the region, once found (BrickSize > 0 finds it before any brick). */
  bool
  GetColorScale(float & scale) const
  {
    scale = m_ColorScale;
    return m_ColorScaleKnown;
  }
  void
  SetColorScale(float scale)
  {
    m_ColorScale = scale;
    m_ColorScaleKnown = true;
  }

  /** The bytes held now, the most held since Configure dropped the bricks, and the bricks built. */
  size_t
  GetBytes() const
  {
    return m_Bytes;
  }
  size_t
  GetPeakBytes() const
  {
    return m_PeakBytes;
  }
  size_t
  GetNumberOfBuilds() const
  {
    return m_Builds;
  }
  void
  ResetStatistics()
  {
    m_PeakBytes = m_Bytes;
    m_Builds = 0;
  }

private:
  struct Entry
  {
    std::unique_ptr<RayCastVoxelRecords> records;
    std::list<long>::iterator recent;
  };

  /** Evicts, while over budget, the most recently used bricks after the \a keep most recent (the
   * brick in use). A render visits each brick once, front to back, so the brick it finished last
   * is the one it needs no more and the next frame from a similar view needs last (the furthest
   * next use); the least recently used would be the one the next frame needs first, so that with
   * a budget below all the bricks every frame rebuilt every brick. */
  void
  Evict(size_t keep)
  {
    while (m_Bytes > m_Budget && m_Recent.size() > keep)
    {
      const auto victim = std::next(m_Recent.begin(), std::ptrdiff_t(keep));
      const long id = *victim;
      m_Recent.erase(victim);
      Entry & entry = m_Bricks[size_t(id)];
      m_Bytes -= entry.records->GetBytes();
      entry.records->ReleaseInto(m_Pool);
      entry.records.reset();
    }
  }

  Key m_Key{};
  RayCastVoxelRecords m_Layout;
  long m_BrickSize{ -1 };
  long m_Count[3]{ 1, 1, 1 };
  std::vector<Entry> m_Bricks;
  std::list<long> m_Recent; // most recent first
  size_t m_Bytes{ 0 };
  size_t m_PeakBytes{ 0 };
  size_t m_Builds{ 0 };
  size_t m_Budget{ 0 };
  std::vector<float> m_Zeros;
  RayCastRecordsPool m_Pool;
  float m_ColorScale{ 1.0f };
  bool m_ColorScaleKnown{ false };
};
} // namespace RayCastDetail
} // end namespace itk

#endif
