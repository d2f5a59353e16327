/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkGradientDotOpacityFilter_hxx
#define itkGradientDotOpacityFilter_hxx

#include "itkGradientDotOpacityFilter.h"
#include "itkColorVolumeMath.h"
#include "itkImageScanlineIterator.h"
#include "itkTotalProgressReporter.h"

#include <cmath>
#include <limits>

namespace itk
{

template <typename TInputImage, typename TOutputImage>
GradientDotOpacityFilter<TInputImage, TOutputImage>::GradientDotOpacityFilter()
{
  this->DynamicMultiThreadingOn();
  this->ThreaderUpdateProgressOff();
}

template <typename TInputImage, typename TOutputImage>
void
GradientDotOpacityFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  ColorVolumeDetail::PadAndCropRequestedRegion(
    const_cast<InputImageType *>(this->GetInput()), this->GetOutput()->GetRequestedRegion(), 1);
}

template <typename TInputImage, typename TOutputImage>
void
GradientDotOpacityFilter<TInputImage, TOutputImage>::DynamicThreadedGenerateData(
  const OutputImageRegionType & outputRegionForThread)
{
  const InputImageType * input = this->GetInput();
  OutputImageType * output = this->GetOutput();
  if (outputRegionForThread.GetNumberOfPixels() == 0)
  {
    return;
  }
  TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());

  const auto & largest = input->GetLargestPossibleRegion();
  const auto & offsetTable = input->GetOffsetTable();
  const InputPixelType * inBuffer = input->GetBufferPointer();
  OutputPixelType * outBuffer = output->GetBufferPointer();
  const ModeEnum mode = m_Mode;
  const RealType huge = std::numeric_limits<RealType>::max();

  const auto dot = [](const InputPixelType & a, const InputPixelType & b) {
    RealType acc = 0;
    for (unsigned int c = 0; c < NumberOfComponents; ++c)
    {
      acc += a[c] * b[c];
    }
    return acc;
  };

  const SizeValueType n = outputRegionForThread.GetSize(0);
  const IndexValueType first0 = largest.GetIndex(0);
  const IndexValueType last0 = first0 + static_cast<IndexValueType>(largest.GetSize(0)) - 1;
  ImageScanlineIterator<OutputImageType> it(output, outputRegionForThread);
  while (!it.IsAtEnd())
  {
    const typename OutputImageType::IndexType index = it.GetIndex();
    const InputPixelType * in = inBuffer + input->ComputeOffset(index);
    OutputPixelType * out = outBuffer + output->ComputeOffset(index);

    // Neighbour lines along axes 1..N-1 exist or not for the whole scanline.
    OffsetValueType lineOffsets[2 * ImageDimension];
    unsigned int numberOfLineNeighbours = 0;
    for (unsigned int k = 1; k < ImageDimension; ++k)
    {
      const IndexValueType first = largest.GetIndex(k);
      const IndexValueType last = first + static_cast<IndexValueType>(largest.GetSize(k)) - 1;
      if (index[k] > first)
      {
        lineOffsets[numberOfLineNeighbours++] = -offsetTable[k];
      }
      if (index[k] < last)
      {
        lineOffsets[numberOfLineNeighbours++] = offsetTable[k];
      }
    }

    for (SizeValueType i = 0; i < n; ++i)
    {
      const InputPixelType & g = in[i];
      const RealType n2 = dot(g, g);
      if (!(n2 > RealType(0) && n2 <= huge))
      {
        out[i] = OutputPixelType(0); // no direction (or non-finite): no opacity
        continue;
      }
      const RealType norm = std::sqrt(n2);
      RealType minCos = RealType(2);
      RealType maxCos = RealType(-2);
      const auto consider = [&](const InputPixelType & h) {
        const RealType m2 = dot(h, h);
        if (m2 > RealType(0) && m2 <= huge)
        {
          RealType c = dot(g, h) / (norm * std::sqrt(m2));
          c = c > RealType(1) ? RealType(1) : (c < RealType(-1) ? RealType(-1) : c);
          minCos = c < minCos ? c : minCos;
          maxCos = c > maxCos ? c : maxCos;
        }
      };
      const IndexValueType x = index[0] + static_cast<IndexValueType>(i);
      if (x > first0)
      {
        consider(in[i - 1]);
      }
      if (x < last0)
      {
        consider(in[i + 1]);
      }
      for (unsigned int j = 0; j < numberOfLineNeighbours; ++j)
      {
        consider(in[OffsetValueType(i) + lineOffsets[j]]);
      }
      RealType value = 0;
      if (maxCos >= RealType(-1)) // at least one neighbour has a direction
      {
        switch (mode)
        {
          case ModeEnum::AngularDifference:
            value = RealType(1) - minCos;
            break;
          case ModeEnum::WeightedAngularDifference:
            value = (RealType(1) - minCos) * norm;
            break;
          case ModeEnum::WeightedAlignment:
            value = (maxCos > RealType(0) ? maxCos : RealType(0)) * norm;
            break;
        }
      }
      out[i] = static_cast<OutputPixelType>(value);
    }
    it.NextLine();
    progress.Completed(n);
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
