/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeRayCastImageFilter_hxx
#define itkColorVolumeRayCastImageFilter_hxx

#include "itkColorVolumeImageFilter.h"
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkRayCastRenderPixel.h"
#include "itkTotalProgressReporter.h"

#include "itkImageRegionConstIterator.h"
#include "itkProcessObject.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <type_traits>

namespace itk
{
template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::ColorVolumeRayCastImageFilter()
{
  this->AddRequiredInputName("OpacityImage", 1);
  this->DynamicMultiThreadingOn();
  this->ThreaderUpdateProgressOff();
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::SetView(ViewEnum view)
{
  VectorType d, u;
  switch (view)
  {
    case ViewEnum::Anterior:
      d = MakeVector(0, 1, 0), u = MakeVector(0, 0, 1);
      break;
    case ViewEnum::Posterior:
      d = MakeVector(0, -1, 0), u = MakeVector(0, 0, 1);
      break;
    case ViewEnum::Left: // the camera at the patient's left (+x), looking toward the right
      d = MakeVector(-1, 0, 0), u = MakeVector(0, 0, 1);
      break;
    case ViewEnum::Right:
      d = MakeVector(1, 0, 0), u = MakeVector(0, 0, 1);
      break;
    case ViewEnum::Superior:
      d = MakeVector(0, 0, -1), u = MakeVector(0, -1, 0);
      break;
    case ViewEnum::Inferior:
      d = MakeVector(0, 0, 1), u = MakeVector(0, -1, 0);
      break;
  }
  this->SetViewDirection(d);
  this->SetViewUp(u);
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::VerifyPreconditions() ITKv5_CONST
{
  Superclass::VerifyPreconditions();
  const auto finite3 = [](const VectorType & v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
  };
  const double dn = m_ViewDirection.GetNorm();
  if (!finite3(m_ViewDirection) || !(dn > 0.0))
  {
    itkExceptionMacro(<< "ViewDirection must be a finite, non-zero vector, got " << m_ViewDirection);
  }
  const double un = m_ViewUp.GetNorm();
  if (!finite3(m_ViewUp) || !(un > 0.0) || std::abs(m_ViewDirection * m_ViewUp) >= (1.0 - 1e-9) * dn * un)
  {
    itkExceptionMacro(<< "ViewUp must be finite, non-zero and not parallel to ViewDirection " << m_ViewDirection
                      << ", got " << m_ViewUp);
  }
  if (!m_Headlight && (!finite3(m_LightDirection) || !(m_LightDirection.GetNorm() > 0.0)))
  {
    itkExceptionMacro(<< "LightDirection must be a finite, non-zero vector, got " << m_LightDirection);
  }
  const auto check = [this](const char * name, double value, bool ok) {
    if (!ok)
    {
      itkExceptionMacro(<< name << " is out of range: " << value);
    }
  };
  check("SampleDistance (mm, > 0, or 0 for the smallest spacing)",
        m_SampleDistance,
        std::isfinite(m_SampleDistance) && m_SampleDistance >= 0.0);
  check("OpacityUnitDistance (mm, > 0, or 0 for the smallest spacing)",
        m_OpacityUnitDistance,
        std::isfinite(m_OpacityUnitDistance) && m_OpacityUnitDistance >= 0.0);
  check("EarlyRayTerminationThreshold (in (0, 1])",
        m_EarlyRayTerminationThreshold,
        m_EarlyRayTerminationThreshold > 0.0 && m_EarlyRayTerminationThreshold <= 1.0);
  check("Zoom (> 0)", m_Zoom, std::isfinite(m_Zoom) && m_Zoom > 0.0);
  check("ViewAngle (degrees, in (0, 180))", m_ViewAngle, m_ViewAngle > 0.0 && m_ViewAngle < 180.0);
  check("CameraDistance (mm, >= 0)", m_CameraDistance, std::isfinite(m_CameraDistance) && m_CameraDistance >= 0.0);
  check("AmbientCoefficient", m_AmbientCoefficient, std::isfinite(m_AmbientCoefficient));
  check("DiffuseCoefficient", m_DiffuseCoefficient, std::isfinite(m_DiffuseCoefficient));
  check("SpecularCoefficient", m_SpecularCoefficient, std::isfinite(m_SpecularCoefficient));
  check("SpecularPower (>= 0)", m_SpecularPower, std::isfinite(m_SpecularPower) && m_SpecularPower >= 0.0);
  for (unsigned int c = 0; c < 4; ++c)
  {
    check("Background component", m_Background[c], std::isfinite(m_Background[c]));
  }
  if (m_OutputSize[0] == 0 || m_OutputSize[1] == 0)
  {
    itkExceptionMacro(<< "OutputSize must be non-zero, got " << m_OutputSize);
  }
  if (m_BrickSize % 8 != 0)
  {
    itkExceptionMacro(<< "BrickSize must be a multiple of 8 voxels (the empty-space blocks), or 0 for the default, got "
                      << m_BrickSize);
  }
  if (m_ClipPlanes.size() > MaximumNumberOfClipPlanes)
  {
    itkExceptionMacro(<< "at most " << MaximumNumberOfClipPlanes << " clip planes, got " << m_ClipPlanes.size());
  }
  for (const auto & plane : m_ClipPlanes)
  {
    if (!finite3(plane.normal) || !(plane.normal.GetNorm() > 0.0))
    {
      itkExceptionMacro(<< "a clip plane's normal must be finite and non-zero, got " << plane.normal);
    }
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::VerifyInputInformation() ITKv5_CONST
{
  const ColorImageType * color = this->GetInput();
  const OpacityImageType * opacity = this->GetOpacityImage();
  if (color->GetLargestPossibleRegion().GetNumberOfPixels() == 0)
  {
    itkExceptionMacro(<< "the color image is empty (size " << color->GetLargestPossibleRegion().GetSize() << ")");
  }
  if (color->GetLargestPossibleRegion().GetSize() != opacity->GetLargestPossibleRegion().GetSize())
  {
    itkExceptionMacro(<< "color image size " << color->GetLargestPossibleRegion().GetSize()
                      << " differs from OpacityImage size " << opacity->GetLargestPossibleRegion().GetSize());
  }
  if (color->GetLargestPossibleRegion().GetIndex() != opacity->GetLargestPossibleRegion().GetIndex())
  {
    itkExceptionMacro(<< "color image start index " << color->GetLargestPossibleRegion().GetIndex()
                      << " differs from OpacityImage start index " << opacity->GetLargestPossibleRegion().GetIndex());
  }
  const double tolerance = 1e-6;
  for (unsigned int k = 0; k < 3; ++k)
  {
    const double s = color->GetSpacing()[k];
    if (!(std::abs(s - opacity->GetSpacing()[k]) <= tolerance * std::abs(s)))
    {
      itkExceptionMacro(<< "color image spacing " << color->GetSpacing() << " differs from OpacityImage spacing "
                        << opacity->GetSpacing());
    }
    if (!(s > 0.0) || !std::isfinite(s))
    {
      itkExceptionMacro(<< "spacing must be finite and positive, got " << color->GetSpacing());
    }
    // A sample distance far below the voxel size only costs time (1e-9 mm would never finish).
    if (m_SampleDistance > 0.0 && m_SampleDistance * MaximumSamplesPerVoxel < s)
    {
      itkExceptionMacro(<< "SampleDistance " << m_SampleDistance << " mm is more than " << MaximumSamplesPerVoxel
                        << " samples per voxel of spacing " << s << " mm");
    }
    if (!(std::abs(color->GetOrigin()[k] - opacity->GetOrigin()[k]) <= tolerance * std::max(1.0, s)))
    {
      itkExceptionMacro(<< "color image origin " << color->GetOrigin() << " differs from OpacityImage origin "
                        << opacity->GetOrigin());
    }
    for (unsigned int j = 0; j < 3; ++j)
    {
      if (!(std::abs(color->GetDirection()(k, j) - opacity->GetDirection()(k, j)) <= tolerance))
      {
        itkExceptionMacro(<< "color image direction " << color->GetDirection()
                          << " differs from OpacityImage direction " << opacity->GetDirection());
      }
    }
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
auto
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::ComputeRenderRegion() const -> RegionType
{
  const ColorImageType * color = this->GetInput();
  const RegionType largest = color->GetLargestPossibleRegion();
  RegionType region = largest;
  if (m_UseCropRegion)
  {
    region = m_CropRegion;
    if (!region.Crop(largest))
    {
      itkExceptionMacro(<< "CropRegion " << m_CropRegion << " does not overlap the volume " << largest);
    }
  }
  else if (m_UseCropBox)
  {
    ContinuousIndex<double, 3> a, b;
    color->TransformPhysicalPointToContinuousIndex(m_CropBoxCorners[0], a);
    color->TransformPhysicalPointToContinuousIndex(m_CropBoxCorners[1], b);
    typename RegionType::IndexType lo, hi;
    for (unsigned int k = 0; k < 3; ++k)
    {
      lo[k] = static_cast<IndexValueType>(std::ceil(std::min(a[k], b[k]) - 1e-9));
      hi[k] = static_cast<IndexValueType>(std::floor(std::max(a[k], b[k]) + 1e-9));
      const IndexValueType first = largest.GetIndex(k);
      const IndexValueType last = first + static_cast<IndexValueType>(largest.GetSize(k)) - 1;
      lo[k] = std::max(lo[k], first);
      hi[k] = std::min(hi[k], last);
      if (hi[k] < lo[k])
      {
        itkExceptionMacro(<< "crop box from " << m_CropBoxCorners[0] << " to " << m_CropBoxCorners[1]
                          << " misses the volume (axis " << k << ")");
      }
    }
    region.SetIndex(lo);
    for (unsigned int k = 0; k < 3; ++k)
    {
      region.SetSize(k, static_cast<SizeValueType>(hi[k] - lo[k] + 1));
    }
  }
  return region;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::UpdateScene()
{
  using namespace RayCastDetail;
  const ColorImageType * color = this->GetInput();
  const RegionType largest = color->GetLargestPossibleRegion();
  m_RenderRegion = this->ComputeRenderRegion();
  RayCastScene & scene = m_Scene;
  scene.camera.SetGeometry(color);
  for (unsigned int k = 0; k < 3; ++k)
  {
    scene.lo[k] = m_RenderRegion.GetIndex(k) - largest.GetIndex(k);
    scene.hi[k] = scene.lo[k] + static_cast<long>(m_RenderRegion.GetSize(k)) - 1;
  }
  RayCastView view;
  for (unsigned int k = 0; k < 3; ++k)
  {
    view.direction[k] = m_ViewDirection[k];
    view.up[k] = m_ViewUp[k];
    view.focalPoint[k] = m_FocalPoint[k];
  }
  view.useFocalPoint = m_UseFocalPoint;
  view.distance = m_CameraDistance;
  view.angle = m_ViewAngle;
  view.zoom = m_Zoom;
  view.perspective = m_Projection == ProjectionEnum::Perspective;
  view.width = m_OutputSize[0];
  view.height = m_OutputSize[1];
  scene.camera.Frame(view);

  const double smallest = std::min({ color->GetSpacing()[0], color->GetSpacing()[1], color->GetSpacing()[2] });
  scene.sampling.Set(m_SampleDistance, m_OpacityUnitDistance, smallest);
  const double lightDirection[3] = { m_LightDirection[0], m_LightDirection[1], m_LightDirection[2] };
  scene.lighting.Set(m_Headlight,
                     lightDirection,
                     scene.camera.forward,
                     m_AmbientCoefficient,
                     m_DiffuseCoefficient,
                     m_SpecularCoefficient,
                     m_SpecularPower,
                     m_Shadows,
                     scene.sampling.step,
                     scene.camera.physicalToIndex);
  scene.shading = m_Shading;
  scene.emptySpaceSkipping = m_EmptySpaceSkipping;
  scene.obliqueSubSampling = m_ObliqueSubSampling;
  scene.cellFacePieces = m_CellFacePieces == CellFacePiecesEnum::On ||
                         (m_CellFacePieces == CellFacePiecesEnum::EyeInside && scene.camera.perspective &&
                          scene.camera.EyeInside(scene.lo, scene.hi));
  scene.earlyRayTerminationThreshold = m_EarlyRayTerminationThreshold;

  // One tile to the right, in index space, for the prefetching. Where a pixel step moves along
  // the records' rows by at most a voxel, neighbouring rays share 64-byte lines (four 16-byte
  // records): every fourth ray fetching the next tile's records is enough; otherwise each ray
  // needs its own.
  double pixelAcross[3];
  scene.camera.PixelAcross(pixelAcross);
  for (int k = 0; k < 3; ++k)
  {
    scene.tileAcross[k] = double(TileSize) * pixelAcross[k];
  }
  scene.fetchEvery =
    std::abs(pixelAcross[1]) < 0.25 && std::abs(pixelAcross[2]) < 0.25 && std::abs(pixelAcross[0]) <= 1.0 ? 4 : 1;

  scene.clipPlanes.Clear();
  for (const ClipPlane & plane : m_ClipPlanes)
  {
    const double point[3] = { plane.point[0], plane.point[1], plane.point[2] };
    const double normal[3] = { plane.normal[0], plane.normal[1], plane.normal[2] };
    scene.clipPlanes.Add(point, normal, scene.camera);
  }
  if (m_CutAway)
  {
    ContinuousIndex<double, 3> middle;
    for (unsigned int k = 0; k < 3; ++k)
    {
      middle[k] = largest.GetIndex(k) + 0.5 * (largest.GetSize(k) - 1.0);
    }
    PointType center;
    color->TransformContinuousIndexToPhysicalPoint(middle, center);
    const double point[3] = { center[0], center[1], center[2] };
    const double normal[3] = { m_ViewDirection[0], m_ViewDirection[1], m_ViewDirection[2] };
    scene.clipPlanes.Add(point, normal, scene.camera); // keeps the half away from the camera
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::GenerateOutputInformation()
{
  // No call to the superclass: the 2-D output geometry is the camera's image plane.
  OutputImageType * output = this->GetOutput();
  this->UpdateScene();
  this->ChooseBricks();
  typename OutputImageType::RegionType region;
  region.SetSize(m_OutputSize);
  output->SetLargestPossibleRegion(region);
  typename OutputImageType::SpacingType spacing;
  spacing.Fill(m_Scene.camera.pixelSize);
  output->SetSpacing(spacing);
  typename OutputImageType::PointType origin;
  origin[0] = -0.5 * (double(m_OutputSize[0]) - 1.0) * m_Scene.camera.pixelSize;
  origin[1] = -0.5 * (double(m_OutputSize[1]) - 1.0) * m_Scene.camera.pixelSize;
  output->SetOrigin(origin);
  output->SetNumberOfComponentsPerPixel(4);
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::GenerateInputRequestedRegion()
{
  ColorVolumeDetail::VerifyInputNotEmpty(this);
  // Only the rendered region of either input is read (rays need nothing else).
  auto * color = const_cast<ColorImageType *>(this->GetInput());
  auto * opacity = const_cast<OpacityImageType *>(this->GetOpacityImage());
  const RegionType region = this->ComputeRenderRegion();
  if (color)
  {
    color->SetRequestedRegion(region);
  }
  if (opacity)
  {
    opacity->SetRequestedRegion(region);
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
SizeValueType
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::DefaultMemoryBudget()
{
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long pageSize = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || pageSize <= 0)
  {
    return SizeValueType(1) << 30;
  }
  return SizeValueType(pages) * SizeValueType(pageSize) / 4;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
auto
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::MakeLayout() const
  -> RayCastDetail::RayCastVoxelRecords
{
  RayCastDetail::RayCastVoxelRecords layout;
  layout.SetLayout(this->GetInput()->GetLargestPossibleRegion().GetIndex(), m_Scene.lo, m_Scene.hi, m_Shading);
  return layout;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::ChooseBricks()
{
  const SizeValueType budget = m_MemoryBudget > 0 ? m_MemoryBudget : DefaultMemoryBudget();
  const RayCastDetail::RayCastVoxelRecords layout = this->MakeLayout();
  const long zero[3] = { 0, 0, 0 };
  const long * padded = layout.GetPadded();
  const long last[3] = { padded[0] - 1, padded[1] - 1, padded[2] - 1 };
  const SizeValueType whole = RayCastDetail::RayCastVoxelRecords::WindowBytes(zero, last);
  const auto megabytes = [](SizeValueType bytes) { return double(bytes) / double(1 << 20); };
  if (m_BrickSize == 0 && whole <= std::min<SizeValueType>(budget, WholeRecordsLimit) && !m_UsePartialRegion)
  {
    m_BrickSizeUsed = 0;
    return;
  }
  this->VerifyPartialRegion();
  m_BrickSizeUsed = m_BrickSize > 0 ? m_BrickSize : 64u;
  // The largest brick: S + 1 records along each axis, the first and last also the padding.
  const SizeValueType largest = RayCastDetail::RayCastBrickCache::LargestBrickBytes(padded, long(m_BrickSizeUsed));
  // Shadow rays read every brick's alpha: it is held whole beside the bricks (RayCastShadowAlpha).
  const SizeValueType shadow = m_Shadows && m_Shading ? RayCastDetail::RayCastShadowAlpha::Bytes(padded) : 0;
  if (shadow > 0 && shadow + largest > budget)
  {
    itkExceptionMacro(<< "with shadows the render region's alpha is held whole (" << megabytes(shadow)
                      << " MiB for the render region " << m_RenderRegion.GetSize() << ") beside one brick of "
                      << m_BrickSizeUsed << "^3 voxels (" << megabytes(largest) << " MiB), above the MemoryBudget of "
                      << megabytes(budget) << " MiB: raise the budget, crop, or turn shadows off");
  }
  if (largest > budget)
  {
    itkExceptionMacro(<< "MemoryBudget of " << megabytes(budget) << " MiB cannot hold one brick of " << m_BrickSizeUsed
                      << "^3 voxels (" << megabytes(largest)
                      << " MiB of voxel records): raise the budget or lower BrickSize");
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::PropagateRequestedRegion(DataObject * output)
{
  if (m_BrickSizeUsed == 0)
  {
    Superclass::PropagateRequestedRegion(output);
    return;
  }
  if (this->m_Updating)
  {
    return;
  }
  ColorVolumeDetail::VerifyInputNotEmpty(this);
  this->EnlargeOutputRequestedRegion(output);
  this->GenerateOutputRequestedRegion(output);
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::UpdateOutputData(DataObject * output)
{
  if (m_BrickSizeUsed == 0)
  {
    Superclass::UpdateOutputData(output);
    return;
  }
  if (this->m_Updating)
  {
    return;
  }
  this->PrepareOutputs();
  this->InvokeEvent(StartEvent());
  this->SetAbortGenerateData(false);
  this->m_Updating = true;
  try
  {
    this->GenerateData();
  }
  catch (...)
  {
    this->m_Updating = false;
    throw;
  }
  this->InvokeEvent(EndEvent());
  for (auto & name : this->GetOutputNames())
  {
    if (this->ProcessObject::GetOutput(name))
    {
      this->ProcessObject::GetOutput(name)->DataHasBeenGenerated();
    }
  }
  this->ReleaseInputs();
  this->m_Updating = false;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::BeforeThreadedGenerateData()
{
  this->UpdateScene();
  const ColorImageType * color = this->GetInput();
  const OpacityImageType * opacity = this->GetOpacityImage();
  const RayCastDetail::RayCastVoxelRecords layout = this->MakeLayout();
  const auto key = RayCastDetail::RayCastVoxelRecords::MakeKey(color, opacity, m_RenderRegion, m_Shading);
  const SizeValueType budget = m_MemoryBudget > 0 ? m_MemoryBudget : DefaultMemoryBudget();
  m_Cache.Configure(layout, key, 0, budget, m_Scene.emptySpace);
  m_Cache.ResetStatistics();
  m_ShadowAlpha.Release(); // shadow rays read the whole records
  m_Scene.shadowAlpha = nullptr;
  const RayCastDetail::RayCastVoxelRecords * records = m_Cache.Find(0);
  if (!records || !records->Holds(key)) // else only the camera, lighting or sampling changed
  {
    auto brick = m_Cache.MakeBrick(0);
    brick->Build(color, opacity, key, m_Scene.camera.physicalToIndex, this->GetMultiThreader(), m_Scene.emptySpace);
    records = m_Cache.Insert(0, std::move(brick));
  }
  m_Scene.records = records;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
auto
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::OverBackground(const float rgba[4]) const
  -> OutputPixelType
{
  constexpr bool integerOutput = std::is_integral<OutputComponentType>::value;
  const double bgAlpha = m_Background[3];
  // Over the background: C + (1 - A) b_a b_rgb, alpha A + (1 - A) b_a.
  const double rest = 1.0 - double(rgba[3]);
  const double out[4] = { double(rgba[0]) + rest * bgAlpha * m_Background[0],
                          double(rgba[1]) + rest * bgAlpha * m_Background[1],
                          double(rgba[2]) + rest * bgAlpha * m_Background[2],
                          double(rgba[3]) + rest * bgAlpha };
  OutputPixelType value;
  for (unsigned int c = 0; c < 4; ++c)
  {
    double v = std::isfinite(out[c]) ? out[c] : 0.0;
    if constexpr (integerOutput)
    {
      v = std::min(std::max(v, 0.0), 1.0);
      value[c] =
        static_cast<OutputComponentType>(std::lround(v * double(std::numeric_limits<OutputComponentType>::max())));
    }
    else
    {
      value[c] = static_cast<OutputComponentType>(v);
    }
  }
  return value;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::RenderTiles(
  const OutputImageRegionType & region,
  OutputImageType * output) const
{
  const bool shading = m_Shading;
  OutputPixelType * buffer = output->GetBufferPointer();
  // Tiles of 8 x 8 rays: neighbouring rays read the same voxel records, so a tile's rays find
  // most of them in cache.
  constexpr IndexValueType Tile = TileSize;
  const IndexValueType x0 = region.GetIndex(0), y0 = region.GetIndex(1);
  const IndexValueType x1 = x0 + IndexValueType(region.GetSize(0)), y1 = y0 + IndexValueType(region.GetSize(1));
  for (IndexValueType ty = y0; ty < y1; ty += Tile)
  {
    for (IndexValueType tx = x0; tx < x1; tx += Tile)
    {
      for (IndexValueType y = ty; y < std::min(ty + Tile, y1); ++y)
      {
        for (IndexValueType x = tx; x < std::min(tx + Tile, x1); ++x)
        {
          Index<2> pixel = { { x, y } };
          float rgba[4];
          if (shading)
          {
            RayCastDetail::RenderPixel<true, VF16C>(m_Scene, pixel, rgba, (x - tx) % m_Scene.fetchEvery == 0);
          }
          else
          {
            RayCastDetail::RenderPixel<false, VF16C>(m_Scene, pixel, rgba, (x - tx) % m_Scene.fetchEvery == 0);
          }
          buffer[output->ComputeOffset(pixel)] = this->OverBackground(rgba);
        }
      }
    }
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::GenerateData()
{
  // Progress: 0 here, then what the bands done on this (the updating) thread add (ITK invokes
  // ProgressEvent only from it), 1 in AfterThreadedGenerateData.
  this->UpdateProgress(0.0f);
  this->AllocateOutputs();
  if (m_BrickSizeUsed > 0)
  {
    this->RenderBricks();
    this->AfterThreadedGenerateData();
    return;
  }
  this->BeforeThreadedGenerateData();
  const OutputImageRegionType region = this->GetOutput()->GetRequestedRegion();
  const SizeValueType bands = (region.GetSize(1) + TileSize - 1) / TileSize;
  const SizeValueType units = std::max<SizeValueType>(
    1, std::min<SizeValueType>(SizeValueType(std::max(this->GetNumberOfWorkUnits(), 1u)), bands));
  std::atomic<SizeValueType> next{ 0 };
  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(static_cast<ThreadIdType>(units));
  threader->ParallelizeArray(
    0,
    units,
    [&](SizeValueType) {
      // AbortGenerateData (set by another thread or a progress observer) is checked per band.
      for (SizeValueType band = next++; band < bands && !this->GetAbortGenerateData(); band = next++)
      {
        OutputImageRegionType part = region;
        part.SetIndex(1, region.GetIndex(1) + IndexValueType(band * TileSize));
        part.SetSize(1, std::min<SizeValueType>(TileSize, region.GetSize(1) - band * TileSize));
        this->DynamicThreadedGenerateData(part);
      }
    },
    nullptr);
  this->CheckAbort();
  this->AfterThreadedGenerateData();
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::DynamicThreadedGenerateData(
  const OutputImageRegionType & outputRegionForThread)
{
  OutputImageType * output = this->GetOutput();
  TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());
  ColorVolumeMath::DispatchWithVectorKernel<RenderKernel<false>, RenderKernel<true>>(
    this, &outputRegionForThread, output);
  progress.Completed(outputRegionForThread.GetNumberOfPixels());
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
bool
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::TransformPhysicalPointToImage(
  const PointType & point,
  ContinuousIndex<double, 2> & pixel) const
{
  const double p[3] = { point[0], point[1], point[2] };
  double q[2];
  const bool visible = m_Scene.camera.Project(p, q);
  if (visible)
  {
    pixel[0] = q[0];
    pixel[1] = q[1];
  }
  return visible;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::PrintSelf(std::ostream & os,
                                                                                   Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "ViewDirection: " << m_ViewDirection << std::endl;
  os << indent << "ViewUp: " << m_ViewUp << std::endl;
  os << indent << "Projection: " << m_Projection << std::endl;
  os << indent << "FocalPoint: " << m_FocalPoint << (m_UseFocalPoint ? "" : " (unused: centre of the box)")
     << std::endl;
  os << indent << "CameraDistance: " << m_CameraDistance << std::endl;
  os << indent << "ViewAngle: " << m_ViewAngle << std::endl;
  os << indent << "Zoom: " << m_Zoom << std::endl;
  os << indent << "OutputSize: " << m_OutputSize << std::endl;
  os << indent << "SampleDistance: " << m_SampleDistance << std::endl;
  os << indent << "OpacityUnitDistance: " << m_OpacityUnitDistance << std::endl;
  os << indent << "EarlyRayTerminationThreshold: " << m_EarlyRayTerminationThreshold << std::endl;
  os << indent << "EmptySpaceSkipping: " << (m_EmptySpaceSkipping ? "On" : "Off") << std::endl;
  os << indent << "ObliqueSubSampling: " << (m_ObliqueSubSampling ? "On" : "Off") << std::endl;
  os << indent << "CellFacePieces: " << m_CellFacePieces << std::endl;
  os << indent << "Background: " << m_Background << std::endl;
  os << indent << "Shading: " << (m_Shading ? "On" : "Off") << std::endl;
  os << indent << "Shadows: " << (m_Shadows ? "On" : "Off") << std::endl;
  os << indent << "AmbientCoefficient: " << m_AmbientCoefficient << std::endl;
  os << indent << "DiffuseCoefficient: " << m_DiffuseCoefficient << std::endl;
  os << indent << "SpecularCoefficient: " << m_SpecularCoefficient << std::endl;
  os << indent << "SpecularPower: " << m_SpecularPower << std::endl;
  os << indent << "Headlight: " << (m_Headlight ? "On" : "Off") << std::endl;
  os << indent << "LightDirection: " << m_LightDirection << std::endl;
  os << indent << "CropRegion: " << (m_UseCropRegion ? "" : "(unused) ") << m_CropRegion << std::endl;
  os << indent << "CropBox: " << (m_UseCropBox ? "" : "(unused) ") << m_CropBoxCorners[0] << " - "
     << m_CropBoxCorners[1] << std::endl;
  os << indent << "CutAway: " << (m_CutAway ? "On" : "Off") << std::endl;
  os << indent << "PartialRegion: " << (m_UsePartialRegion ? "" : "(unused) ") << m_PartialRegion << std::endl;
  os << indent << "MemoryBudget: " << m_MemoryBudget << (m_MemoryBudget ? "" : " (default)") << std::endl;
  os << indent << "BrickSize: " << m_BrickSize << (m_BrickSize ? "" : " (default)") << std::endl;
  os << indent << "ClipPlanes: " << m_ClipPlanes.size() << std::endl;
  for (const auto & plane : m_ClipPlanes)
  {
    os << indent.GetNextIndent() << "point " << plane.point << " normal " << plane.normal << std::endl;
  }
}

} // end namespace itk

#include "itkColorVolumeRayCastImageFilterBricks.hxx"

#endif
