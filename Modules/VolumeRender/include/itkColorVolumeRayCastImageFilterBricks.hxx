/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeRayCastImageFilterBricks_hxx
#define itkColorVolumeRayCastImageFilterBricks_hxx

// The render in bricks of ColorVolumeRayCastImageFilter (included by its .hxx): pulling a brick's
// inputs, building or finding its records, and marching the rays brick by brick.

#include "itkColorVolumeRayCastImageFilter.h"
#include "itkImageRegionConstIterator.h"
#include "itkRayCastRenderPixel.h"

#include <algorithm>
#include <atomic>
#include <numeric>

namespace itk
{
template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <typename TImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::PullRegion(const TImage * image,
                                                                                    const RegionType & region,
                                                                                    const char * name)
{
  auto * data = const_cast<TImage *>(image);
  data->SetRequestedRegion(region);
  data->PropagateRequestedRegion();
  data->UpdateOutputData();
  if (!data->GetBufferedRegion().IsInside(region))
  {
    itkExceptionMacro(<< "the " << name << " buffer " << data->GetBufferedRegion()
                      << " does not hold the brick's region " << region);
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
float
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::ColorScaleByBricks()
{
  if constexpr (std::is_integral<ColorComponentType>::value)
  {
    return 1.0f;
  }
  float scale = 1.0f;
  if (m_Cache.GetColorScale(scale))
  {
    return scale;
  }
  // The largest finite component of the render region, brick by brick (as the records find it).
  const ColorImageType * color = this->GetInput();
  for (long id = 0; id < m_Cache.GetNumberOfBricks(); ++id)
  {
    RegionType colorRegion, opacityRegion;
    if (!m_Cache.MakeBrick(id)->InputRegions(colorRegion, opacityRegion) || colorRegion.GetNumberOfPixels() == 0)
    {
      continue;
    }
    this->PullRegion(color, colorRegion, "color image");
    ImageRegionConstIterator<ColorImageType> it(color, colorRegion);
    for (; !it.IsAtEnd(); ++it)
    {
      for (unsigned int k = 0; k < 3; ++k)
      {
        const float v = static_cast<float>(it.Get()[k]);
        scale = (std::isfinite(v) && v > scale) ? v : scale;
      }
    }
  }
  m_Cache.SetColorScale(scale);
  return scale;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
auto
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::AcquireBrick(
  long id,
  const RayCastDetail::RayCastVoxelRecords::Key & key,
  float colorScale) -> const RayCastDetail::RayCastVoxelRecords *
{
  if (const RayCastDetail::RayCastVoxelRecords * held = m_Cache.Find(id))
  {
    return held;
  }
  auto brick = m_Cache.MakeBrick(id);
  RegionType colorRegion, opacityRegion;
  bool any = brick->InputRegions(colorRegion, opacityRegion);
  const OpacityImageType * opacity = this->GetOpacityImage();
  if (any)
  {
    this->PullRegion(opacity, opacityRegion, "OpacityImage");
    // Any opacity that the records' 16 bits keep (NaN and negatives are transparent)?
    any = false;
    ImageRegionConstIterator<OpacityImageType> it(opacity, opacityRegion);
    for (; !it.IsAtEnd() && !any; ++it)
    {
      const float a = static_cast<float>(it.Get());
      any = a > 0.0f && std::min(a, 1.0f) * 65535.0f >= 0.5f;
    }
  }
  if (!any)
  {
    brick->UseZeros(m_Cache.Zeros(), key, colorScale); // its empty-space blocks stay empty
  }
  else
  {
    const ColorImageType * color = this->GetInput();
    this->PullRegion(color, colorRegion, "color image");
    brick->Build(color,
                 opacity,
                 key,
                 m_Scene.camera.physicalToIndex,
                 this->GetMultiThreader(),
                 m_Scene.emptySpace,
                 colorScale,
                 &m_Cache.GetPool());
  }
  return m_Cache.Insert(id, std::move(brick));
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::VerifyPartialRegion() const
{
  if (!m_UsePartialRegion)
  {
    return;
  }
  if (m_BrickSize == 0)
  {
    itkExceptionMacro(<< "PartialRegion " << m_PartialRegion << " needs a BrickSize (> 0) to align with");
  }
  if (!std::is_integral<ColorComponentType>::value)
  {
    itkExceptionMacro(
      << "PartialRegion needs integer color: float color's scale is found over the whole render region");
  }
  if (m_Shadows && m_Shading)
  {
    itkExceptionMacro(<< "PartialRegion cannot render shadows: shadow rays read every brick");
  }
  const long S = long(m_BrickSize);
  for (unsigned int k = 0; k < 3; ++k)
  {
    const long lo = long(m_PartialRegion.GetIndex(k)) - long(m_RenderRegion.GetIndex(k));
    const long hi = lo + long(m_PartialRegion.GetSize(k));
    const long size = long(m_RenderRegion.GetSize(k));
    if (lo < 0 || hi > size || hi <= lo || lo % S != 0 || (hi % S != 0 && hi != size))
    {
      itkExceptionMacro(<< "PartialRegion " << m_PartialRegion << " is not a union of the render region "
                        << m_RenderRegion << "'s bricks of BrickSize " << m_BrickSize << " (axis " << k << ")");
    }
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
bool
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::RendersBrick(long id) const
{
  if (!m_UsePartialRegion)
  {
    return true;
  }
  const long * count = m_Cache.GetCount();
  const long b[3] = { id % count[0], (id / count[0]) % count[1], id / (count[0] * count[1]) };
  for (unsigned int k = 0; k < 3; ++k)
  {
    const long start = b[k] * long(m_BrickSizeUsed);
    const long lo = long(m_PartialRegion.GetIndex(k)) - long(m_RenderRegion.GetIndex(k));
    if (start < lo || start >= lo + long(m_PartialRegion.GetSize(k)))
    {
      return false;
    }
  }
  return true;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
auto
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::GetPartialRegionFootprint() const
  -> OutputImageRegionType
{
  OutputImageRegionType largest = this->GetOutput()->GetLargestPossibleRegion();
  if (!m_UsePartialRegion)
  {
    return largest;
  }
  // The part's box (one voxel wider: its cells' corners and gradients) projected, one pixel more:
  // rays outside cannot meet it. A corner behind the eye: every ray.
  const ColorImageType * color = this->GetInput();
  double box[2][2] = { { 1e300, 1e300 }, { -1e300, -1e300 } };
  for (int c = 0; c < 8; ++c)
  {
    ContinuousIndex<double, 3> index;
    for (unsigned int k = 0; k < 3; ++k)
    {
      index[k] = (c >> k) & 1 ? double(m_PartialRegion.GetIndex(k) + IndexValueType(m_PartialRegion.GetSize(k)))
                              : double(m_PartialRegion.GetIndex(k)) - 1.0;
    }
    PointType point;
    color->TransformContinuousIndexToPhysicalPoint(index, point);
    ContinuousIndex<double, 2> q;
    if (!this->TransformPhysicalPointToImage(point, q))
    {
      return largest;
    }
    for (unsigned int k = 0; k < 2; ++k)
    {
      box[0][k] = std::min(box[0][k], q[k]);
      box[1][k] = std::max(box[1][k], q[k]);
    }
  }
  OutputImageRegionType footprint;
  for (unsigned int k = 0; k < 2; ++k)
  {
    const double lo = std::max(std::floor(box[0][k]) - 1.0, double(largest.GetIndex(k)));
    const double hi =
      std::min(std::ceil(box[1][k]) + 1.0, double(largest.GetIndex(k)) + double(largest.GetSize(k)) - 1.0);
    footprint.SetIndex(k, IndexValueType(lo));
    footprint.SetSize(k, hi >= lo ? SizeValueType(hi - lo + 1.0) : 0);
  }
  return footprint;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
std::vector<uint32_t>
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::PartialPixels(
  const OutputImageRegionType & region) const
{
  std::vector<uint32_t> all;
  OutputImageRegionType rays = this->GetPartialRegionFootprint();
  if (!rays.Crop(region))
  {
    return all;
  }
  const uint32_t width = uint32_t(region.GetSize(0));
  for (IndexValueType y = rays.GetIndex(1); y < rays.GetIndex(1) + IndexValueType(rays.GetSize(1)); ++y)
  {
    for (IndexValueType x = rays.GetIndex(0); x < rays.GetIndex(0) + IndexValueType(rays.GetSize(0)); ++x)
    {
      all.push_back(uint32_t(y - region.GetIndex(1)) * width + uint32_t(x - region.GetIndex(0)));
    }
  }
  return all;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
auto
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::GetBrickRegionsFrontToBack()
  -> std::vector<RegionType>
{
  if (m_BrickSize == 0)
  {
    itkExceptionMacro(<< "GetBrickRegionsFrontToBack needs a BrickSize (> 0)");
  }
  this->UpdateScene();
  const RayCastDetail::RayCastVoxelRecords layout = this->MakeLayout();
  RayCastDetail::RayCastBrickCache bricks;
  RayCastDetail::RayCastEmptySpaceMap unused;
  bricks.Configure(layout, RayCastDetail::RayCastVoxelRecords::Key{}, long(m_BrickSize), 0, unused);
  double eye[3], direction[3];
  this->EyeAndDirection(eye, direction);
  std::vector<RegionType> regions;
  const long * count = bricks.GetCount();
  for (const long id : bricks.VisibilityOrder(m_Scene.camera.perspective, eye, direction))
  {
    const long b[3] = { id % count[0], (id / count[0]) % count[1], id / (count[0] * count[1]) };
    RegionType region;
    for (unsigned int k = 0; k < 3; ++k)
    {
      const long start = b[k] * long(m_BrickSize);
      const long end = b[k] == count[k] - 1 ? long(m_RenderRegion.GetSize(k)) : start + long(m_BrickSize);
      region.SetIndex(k, m_RenderRegion.GetIndex(k) + start);
      region.SetSize(k, SizeValueType(end - start));
    }
    regions.push_back(region);
  }
  return regions;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::EyeAndDirection(double eye[3],
                                                                                         double direction[3]) const
{
  const double rel[3] = { m_Scene.camera.eye[0] - m_Scene.camera.origin[0],
                          m_Scene.camera.eye[1] - m_Scene.camera.origin[1],
                          m_Scene.camera.eye[2] - m_Scene.camera.origin[2] };
  RayCastDetail::MatVec(m_Scene.camera.physicalToIndex, rel, eye);
  RayCastDetail::MatVec(m_Scene.camera.physicalToIndex, m_Scene.camera.forward, direction);
  for (int k = 0; k < 3; ++k)
  {
    eye[k] -= double(m_Scene.lo[k] - RayCastDetail::RayCastVoxelRecords::PadLow); // padded coordinates
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::CheckAbort() const
{
  if (this->GetAbortGenerateData())
  {
    ProcessAborted aborted(__FILE__, __LINE__);
    aborted.SetDescription("ColorVolumeRayCastImageFilter: render aborted");
    throw aborted;
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::MarchRays(const uint32_t * pixels,
                                                                                   size_t count,
                                                                                   RayState * states,
                                                                                   PausedRays * paused) const
{
  const OutputImageRegionType region = this->GetOutput()->GetRequestedRegion();
  const SizeValueType width = region.GetSize(0);
  for (size_t i = 0; i < count; ++i)
  {
    const uint32_t p = pixels[i];
    const Index<2> pixel = { { region.GetIndex(0) + IndexValueType(p % width),
                               region.GetIndex(1) + IndexValueType(p / width) } };
    RayCastDetail::RayMarchState state;
    state.next = states[p].next;
    state.acc = states[p].acc;
    state.piecesSoFar = states[p].piecesSoFar;
    const bool stopped = m_Shading ? RayCastDetail::MarchPixel<true, VF16C>(m_Scene, pixel, state, false)
                                   : RayCastDetail::MarchPixel<false, VF16C>(m_Scene, pixel, state, false);
    states[p].next = state.next;
    states[p].acc = state.acc;
    states[p].piecesSoFar = state.piecesSoFar;
    if (stopped)
    {
      paused->emplace_back(p, m_Cache.BrickOf(state.cell));
    }
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::MarchRaysInParallel(const uint32_t * pixels,
                                                                                             size_t count,
                                                                                             RayState * states,
                                                                                             PausedRays & paused)
{
  constexpr size_t Chunk = 64;
  const size_t chunks = (count + Chunk - 1) / Chunk;
  const SizeValueType units =
    std::max<SizeValueType>(1, std::min<SizeValueType>(std::max(this->GetNumberOfWorkUnits(), 1u), chunks));
  std::vector<PausedRays> parts(units);
  std::atomic<size_t> next{ 0 };
  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(static_cast<ThreadIdType>(units));
  threader->ParallelizeArray(
    0,
    units,
    [&](SizeValueType unit) {
      for (size_t chunk = next++; chunk < chunks; chunk = next++)
      {
        const size_t first = chunk * Chunk;
        ColorVolumeMath::DispatchWithVectorKernel<MarchKernel<false>, MarchKernel<true>>(
          this, pixels + first, std::min(Chunk, count - first), states, &parts[unit]);
      }
    },
    nullptr);
  for (const PausedRays & part : parts)
  {
    paused.insert(paused.end(), part.begin(), part.end());
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
float
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::ShadowAlphaByBricks(
  const RayCastDetail::RayCastVoxelRecords & layout,
  const std::vector<long> & order,
  const RayCastDetail::RayCastVoxelRecords::Key & key,
  float colorScale)
{
  if (!m_ShadowAlpha.Holds(key))
  {
    m_ShadowAlpha.Reset(layout, m_Scene.lo, key);
    for (size_t i = 0; i < order.size(); ++i)
    {
      this->CheckAbort();
      m_ShadowAlpha.Add(*this->AcquireBrick(order[i], key, colorScale));
      this->UpdateProgress(0.5f * float(i + 1) / float(order.size() + 1));
    }
    m_ShadowAlpha.Complete();
    m_Scene.shadowAlpha = &m_ShadowAlpha;
    return 0.5f;
  }
  m_Scene.shadowAlpha = &m_ShadowAlpha;
  return 0.0f;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::MarchThroughBrick(
  long id,
  const RayCastDetail::RayCastVoxelRecords::Key & key,
  float colorScale,
  std::vector<uint32_t> & rays,
  RayState * states,
  PausedRays & paused)
{
  using namespace RayCastDetail;
  // Outside PartialRegion a brick reads as transparent, its inputs never requested.
  std::unique_ptr<RayCastVoxelRecords> transparent;
  if (this->RendersBrick(id))
  {
    m_Scene.records = this->AcquireBrick(id, key, colorScale);
  }
  else
  {
    transparent = m_Cache.MakeBrick(id);
    transparent->UseZeros(m_Cache.Zeros(), key, colorScale);
    m_Scene.records = transparent.get();
  }
  std::sort(rays.begin(), rays.end()); // neighbouring rays read neighbouring records
  this->MarchRaysInParallel(rays.data(), rays.size(), states, paused);
  m_Scene.records = nullptr;
  for (const auto & ray : paused)
  {
    if (ray.second == id)
    {
      itkExceptionMacro(<< "a ray stopped in brick " << id << " at a cell that brick serves");
    }
  }
  if (m_UsePartialRegion && this->RendersBrick(id))
  {
    // A ray leaving the (convex) part never returns to it: what follows reads as transparent.
    paused.erase(
      std::remove_if(paused.begin(),
                     paused.end(),
                     [this](const std::pair<uint32_t, long> & ray) { return !this->RendersBrick(ray.second); }),
      paused.end());
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::RenderBricks()
{
  using namespace RayCastDetail;
  this->UpdateScene();
  const ColorImageType * color = this->GetInput();
  const OpacityImageType * opacity = this->GetOpacityImage();
  const RayCastVoxelRecords layout = this->MakeLayout();
  const auto key = RayCastVoxelRecords::MakeKey(color, opacity, m_RenderRegion, m_Shading);
  const SizeValueType budget = m_MemoryBudget > 0 ? m_MemoryBudget : DefaultMemoryBudget();
  m_Scene.shadowAlpha = nullptr;
  const bool shadows = m_Shadows && m_Shading;
  const SizeValueType shadowBytes = shadows ? RayCastShadowAlpha::Bytes(layout.GetPadded()) : 0;
  if (!shadows)
  {
    m_ShadowAlpha.Release();
  }
  m_Cache.Configure(layout, key, long(m_BrickSizeUsed), budget - shadowBytes, m_Scene.emptySpace);
  m_Cache.ResetStatistics();
  const float colorScale = this->ColorScaleByBricks();

  OutputImageType * output = this->GetOutput();
  const OutputImageRegionType region = output->GetRequestedRegion();
  const size_t pixels = region.GetNumberOfPixels();
  if (pixels > size_t(std::numeric_limits<uint32_t>::max()))
  {
    itkExceptionMacro(<< "OutputSize " << m_OutputSize << " has too many pixels for rendering in bricks");
  }
  std::vector<RayState> states(pixels,
                               RayState{ std::numeric_limits<long>::min(), RayAccumulation{}, PartPiecesSoFar{} });
  std::vector<std::vector<uint32_t>> queues(size_t(m_Cache.GetNumberOfBricks()));
  const auto enqueue = [&](const PausedRays & paused) {
    for (const auto & ray : paused)
    {
      queues[size_t(ray.second)].push_back(ray.first);
    }
  };

  // Every ray marched through no records stops at its first sample: the brick it starts in.
  {
    RayCastVoxelRecords none = layout;
    const long nowhere[3] = { 0, 0, 0 };
    none.SetWindow(nowhere, nowhere);
    none.UseZeros(m_Cache.Zeros(), key, colorScale);
    m_Scene.records = &none;
    std::vector<uint32_t> all = this->PartialPixels(region);
    PausedRays paused;
    this->MarchRaysInParallel(all.data(), all.size(), states.data(), paused);
    enqueue(paused);
    m_Scene.records = nullptr;
  }

  // The bricks front to back; each ray continues in the brick it enters, later in the order.
  double eye[3], direction[3];
  this->EyeAndDirection(eye, direction);
  const std::vector<long> order = m_Cache.VisibilityOrder(m_Scene.camera.perspective, eye, direction);
  // Shadows: every brick's alpha first, whole, in the order the view rays then visit the bricks
  // (the cache keeps the first ones it builds for them).
  const float progressDone = shadows ? this->ShadowAlphaByBricks(layout, order, key, colorScale) : 0.0f;
  std::vector<size_t> rank(order.size());
  for (size_t i = 0; i < order.size(); ++i)
  {
    rank[size_t(order[i])] = i;
  }
  for (bool again = true; again;)
  {
    again = false;
    for (size_t i = 0; i < order.size(); ++i)
    {
      const long id = order[i];
      std::vector<uint32_t> & queue = queues[size_t(id)];
      if (queue.empty())
      {
        continue;
      }
      this->CheckAbort();
      std::vector<uint32_t> rays;
      rays.swap(queue);
      PausedRays paused;
      this->MarchThroughBrick(id, key, colorScale, rays, states.data(), paused);
      for (const auto & ray : paused)
      {
        again = again || rank[size_t(ray.second)] < i; // a ray back toward the eye (not in a valid order)
      }
      enqueue(paused);
      this->UpdateProgress(progressDone + (1.0f - progressDone) * float(i + 1) / float(order.size() + 1));
    }
  }

  m_Scene.shadowAlpha = nullptr;
  OutputPixelType * buffer = output->GetBufferPointer();
  const SizeValueType width = region.GetSize(0);
  for (size_t p = 0; p < pixels; ++p)
  {
    const Index<2> pixel = { { region.GetIndex(0) + IndexValueType(p % width),
                               region.GetIndex(1) + IndexValueType(p / width) } };
    const float rgba[4] = { states[p].acc.C[0], states[p].acc.C[1], states[p].acc.C[2], states[p].acc.A };
    buffer[output->ComputeOffset(pixel)] = this->OverBackground(rgba);
  }
}

} // end namespace itk

#endif
