/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkGradientDotOpacityFilter_hxx
#define itkGradientDotOpacityFilter_hxx

#include "itkGradientDotOpacityFilter.h"
#include "itkImageScanlineConstIterator.h"
#include "itkImageScanlineIterator.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace itk
{
template <typename TInputImage, typename TOutputImage>
GradientDotOpacityFilter<TInputImage, TOutputImage>::GradientDotOpacityFilter()
{
  this->SetInputRadius(1);
}

template <typename TInputImage, typename TOutputImage>
auto
GradientDotOpacityFilter<TInputImage, TOutputImage>::Ring::RecordOf(const OutputIndexType & index) const -> RealType *
{
  size_t r = ImageDimension == 1 ? 0 : size_t((index[Z] - apron.GetIndex(Z)) % 3) * linesPerSection;
  for (unsigned int k = 1; k < Z; ++k)
  {
    r += size_t((index[k] - apron.GetIndex(k)) * lineStride[k]);
  }
  return data + r * record;
}

template <typename TInputImage, typename TOutputImage>
void
GradientDotOpacityFilter<TInputImage, TOutputImage>::Ring::FillNoDirection(RealType * rec,
                                                                           size_t first,
                                                                           size_t count) const
{
  ColorVolumeDetail::FillNoDirection<RealType, C>(rec, stride, first, count);
}

template <typename TInputImage, typename TOutputImage>
auto
GradientDotOpacityFilter<TInputImage, TOutputImage>::MakeRing(const OutputImageRegionType & band,
                                                              size_t stride,
                                                              std::vector<RealType> & storage) const -> Ring
{
  Ring ring;
  ring.apron = band;
  ring.apron.PadByRadius(1);
  ring.apron.Crop(this->GetInput()->GetLargestPossibleRegion());
  ring.stride = stride;
  ring.record = (C + 1) * stride;
  ring.linesPerSection = 1;
  for (unsigned int k = 1; k < Z; ++k)
  {
    ring.lineStride[k] = OffsetValueType(ring.linesPerSection);
    ring.linesPerSection *= size_t(ring.apron.GetSize(k));
  }
  const size_t ringSlots = ImageDimension == 1 ? 1u : 3u;
  const size_t ringSize = (ringSlots * ring.linesPerSection + 1) * ring.record;
  if (storage.size() < ringSize)
  {
    storage.resize(ringSize);
  }
  ring.data = storage.data();
  ring.noDirection = ring.data + ringSlots * ring.linesPerSection * ring.record;
  ring.FillNoDirection(ring.noDirection, 0, stride);
  ring.computedUpTo = ring.apron.GetIndex(Z) - 1;
  return ring;
}

template <typename TInputImage, typename TOutputImage>
void
GradientDotOpacityFilter<TInputImage, TOutputImage>::ComputeRingThrough(Ring & ring, IndexValueType z) const
{
  const InputImageType * input = this->GetInput();
  const IndexValueType lastZ = ring.apron.GetIndex(Z) + IndexValueType(ring.apron.GetSize(Z)) - 1;
  z = ImageDimension == 1 ? lastZ : std::min(z, lastZ);
  while (ring.computedUpTo < z)
  {
    ++ring.computedUpTo;
    OutputImageRegionType section = ring.apron;
    if (ImageDimension > 1)
    {
      section.SetIndex(Z, ring.computedUpTo);
      section.SetSize(Z, 1);
    }
    ImageScanlineConstIterator<InputImageType> line(input, section);
    while (!line.IsAtEnd())
    {
      RealType * rec = ring.RecordOf(line.GetIndex());
      ring.FillNoDirection(rec, 0, 1);
      ring.FillNoDirection(rec, size_t(ring.apron.GetSize(0)) + 1, 1);
      ColorVolumeMath::Dispatch<ColorVolumeDetail::GradientDotUnitsKernel<RealType, NumberOfComponents>>(
        input->GetBufferPointer() + input->ComputeOffset(line.GetIndex()),
        rec + 1,
        ring.stride,
        size_t(ring.apron.GetSize(0)));
      line.NextLine();
    }
    if (ImageDimension == 1)
    {
      ring.computedUpTo = lastZ;
    }
  }
}

template <typename TInputImage, typename TOutputImage>
void
GradientDotOpacityFilter<TInputImage, TOutputImage>::ProcessBand(const OutputImageRegionType & band,
                                                                 size_t stride,
                                                                 std::vector<RealType> & storage,
                                                                 TotalProgressReporter & progress)
{
  const auto & largest = this->GetInput()->GetLargestPossibleRegion();
  OutputImageType * output = this->GetOutput();
  Ring ring = this->MakeRing(band, stride, storage);
  const SizeValueType n = band.GetSize(0);
  const OffsetValueType x0 = band.GetIndex(0) - ring.apron.GetIndex(0) + 1;
  ImageScanlineIterator<OutputImageType> it(output, band);
  while (!it.IsAtEnd())
  {
    const OutputIndexType index = it.GetIndex();
    this->ComputeRingThrough(ring, index[Z] + 1);
    // The neighbour lines along axes 1..N-1, or the line of no direction where the image ends.
    const RealType * lines[2 * ImageDimension];
    for (unsigned int k = 1; k < ImageDimension; ++k)
    {
      const IndexValueType first = largest.GetIndex(k);
      const IndexValueType last = first + static_cast<IndexValueType>(largest.GetSize(k)) - 1;
      auto neighbour = index;
      --neighbour[k];
      lines[2 * (k - 1)] = (index[k] > first ? ring.RecordOf(neighbour) : ring.noDirection) + x0;
      neighbour[k] += 2;
      lines[2 * (k - 1) + 1] = (index[k] < last ? ring.RecordOf(neighbour) : ring.noDirection) + x0;
    }
    ColorVolumeMath::Dispatch<
      ColorVolumeDetail::GradientDotLineKernel<RealType, NumberOfComponents, 2 * (ImageDimension - 1)>>(
      static_cast<const RealType *>(ring.RecordOf(index) + x0),
      static_cast<const RealType * const *>(lines),
      stride,
      output->GetBufferPointer() + output->ComputeOffset(index),
      size_t(n),
      m_Mode);
    it.NextLine();
    progress.Completed(n);
  }
}

template <typename TInputImage, typename TOutputImage>
void
GradientDotOpacityFilter<TInputImage, TOutputImage>::DynamicThreadedGenerateData(
  const OutputImageRegionType & outputRegionForThread)
{
  if (outputRegionForThread.GetNumberOfPixels() == 0)
  {
    return;
  }
  TotalProgressReporter progress(this, this->GetOutput()->GetRequestedRegion().GetNumberOfPixels());
  const auto & largest = this->GetInput()->GetLargestPossibleRegion();

  // Unit vectors and norms of every voxel a band reads (its region and the one-voxel apron inside
  // the image) are computed once per voxel into a ring of three cross-sections of the outermost
  // axis Z (the scanlines are visited with Z non-decreasing): Z - 1, Z and Z + 1 are all a line
  // needs. Each line's record holds C + 1 planes of `stride` cells: the apron's line with one cell
  // of no direction before and after it (`stride` fits the widest apron of the work unit). One
  // more record, all of no direction, stands for the neighbour lines outside the image. For a 1-D
  // image the one line is the whole table. In 3-D and more the work unit is walked in bands along
  // axis 1 whose ring stays within about 256 KB (the L2 cache), so that the three cross-sections
  // a line reads stay in cache (the apron rows of each band are computed twice; a band has at
  // least 8 rows, so that is at most a quarter more).
  const size_t stride = size_t(std::min(outputRegionForThread.GetSize(0) + 2, largest.GetSize(0))) + 2;
  std::vector<RealType> storage;
  if constexpr (ImageDimension >= 3)
  {
    size_t otherLines = 1; // the lines of one cross-section per row of axis 1
    for (unsigned int k = 2; k < Z; ++k)
    {
      otherLines *= size_t(std::min(outputRegionForThread.GetSize(k) + 2, largest.GetSize(k)));
    }
    const size_t fit = (size_t(256) << 10) / (3 * (C + 1) * stride * sizeof(RealType) * otherLines);
    const SizeValueType bandRows =
      std::min(outputRegionForThread.GetSize(1), SizeValueType(std::max<size_t>(8, fit > 2 ? fit - 2 : 0)));
    OutputImageRegionType band = outputRegionForThread;
    const IndexValueType end1 = outputRegionForThread.GetIndex(1) + IndexValueType(outputRegionForThread.GetSize(1));
    for (IndexValueType start1 = outputRegionForThread.GetIndex(1); start1 < end1; start1 += IndexValueType(bandRows))
    {
      band.SetIndex(1, start1);
      band.SetSize(1, SizeValueType(std::min<IndexValueType>(IndexValueType(bandRows), end1 - start1)));
      this->ProcessBand(band, stride, storage, progress);
    }
  }
  else
  {
    this->ProcessBand(outputRegionForThread, stride, storage, progress);
  }
}

template <typename TInputImage, typename TOutputImage>
void
GradientDotOpacityFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Mode: " << m_Mode << std::endl;
}

} // end namespace itk

#endif
