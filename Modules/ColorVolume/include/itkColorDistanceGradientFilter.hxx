/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorDistanceGradientFilter_hxx
#define itkColorDistanceGradientFilter_hxx

#include "itkColorDistanceGradientFilter.h"
#include "itkColorVolumeStreamingStores.h"
#include "itkImageScanlineIterator.h"
#include "itkTotalProgressReporter.h"

#include <algorithm>
#include <cmath>
#include <memory>

namespace itk
{

template <typename TInputImage, typename TOutputImage>
ColorDistanceGradientFilter<TInputImage, TOutputImage>::ColorDistanceGradientFilter()
{
  this->SetInputRadius(1);
}

template <typename TInputImage, typename TOutputImage>
void
ColorDistanceGradientFilter<TInputImage, TOutputImage>::VerifyPreconditions() ITKv5_CONST
{
  Superclass::VerifyPreconditions();
  for (unsigned int c = 0; c < NumberOfComponents; ++c)
  {
    if (!std::isfinite(m_ChannelWeights[c]))
    {
      itkExceptionMacro(<< "ChannelWeights[" << c << "] must be finite, got " << m_ChannelWeights[c]);
    }
  }
}

template <typename TInputImage, typename TOutputImage>
void
ColorDistanceGradientFilter<TInputImage, TOutputImage>::VerifyInputInformation() ITKv5_CONST
{
  Superclass::VerifyInputInformation();
  if (m_UseImageSpacing)
  {
    const auto & spacing = this->GetInput()->GetSpacing();
    for (unsigned int k = 0; k < ImageDimension; ++k)
    {
      if (!(std::isfinite(spacing[k]) && spacing[k] > 0.0))
      {
        itkExceptionMacro(<< "UseImageSpacing needs a finite, positive input spacing; spacing[" << k
                          << "] = " << spacing[k]);
      }
    }
  }
}

template <typename TInputImage, typename TOutputImage>
auto
ColorDistanceGradientFilter<TInputImage, TOutputImage>::MakeLineContext(const OutputImageRegionType & region) const
  -> LineContext
{
  const InputImageType * input = this->GetInput();
  LineContext c;
  c.input = input;
  c.inBuffer = input->GetBufferPointer();
  for (unsigned int k = 0; k < NumberOfComponents; ++k)
  {
    c.weights[k] = static_cast<RealType>(m_ChannelWeights[k]);
  }
  const auto & buffered = input->GetBufferedRegion();
  for (unsigned int k = 0; k < ImageDimension; ++k)
  {
    c.scale[k] = m_UseImageSpacing ? static_cast<RealType>(1.0 / (2.0 * input->GetSpacing()[k])) : RealType(1);
    c.strides[k] = input->GetOffsetTable()[k];
    c.firstIndex[k] = buffered.GetIndex(k);
    c.lastIndex[k] = c.firstIndex[k] + static_cast<IndexValueType>(buffered.GetSize(k)) - 1;
  }
  c.x0 = region.GetIndex(0);
  c.x1 = c.x0 + static_cast<IndexValueType>(region.GetSize(0)) - 1;
  c.avx512 = false;
#if ITK_COLORVOLUME_DISPATCH
  c.avx512 = ColorVolumeDetail::
               UseInterleavedGradientKernel<ImageDimension, NumberOfComponents, InputPixelType, OutputPixelType> &&
             ColorVolumeMath::GetInstructionSet() == ColorVolumeMath::InstructionSet::AVX512;
#endif
  return c;
}

template <typename TInputImage, typename TOutputImage>
void
ColorDistanceGradientFilter<TInputImage, TOutputImage>::ComputeLine(const LineContext & c,
                                                                    const OutputIndexType & index,
                                                                    IndexValueType xa,
                                                                    IndexValueType xb,
                                                                    OutputPixelType * out)
{
  // Along axes 1..N-1 the clamped neighbours are the same for the whole line
  // (ColorVolumeDetail::ColorDistanceGradientClampedLine clamps along axis 0).
  const InputPixelType * in = c.inBuffer + c.input->ComputeOffset(index);
  OffsetValueType hiOffset[ImageDimension], loOffset[ImageDimension];
  for (unsigned int k = 1; k < ImageDimension; ++k)
  {
    hiOffset[k] = index[k] < c.lastIndex[k] ? c.strides[k] : 0;
    loOffset[k] = index[k] > c.firstIndex[k] ? -c.strides[k] : 0;
  }
  ColorVolumeDetail::ColorDistanceGradientClampedLine<RealType, ImageDimension, NumberOfComponents>(
    in + (xa - c.x0),
    out,
    xa,
    xb,
    c.firstIndex[0],
    c.lastIndex[0],
    hiOffset,
    loOffset,
    static_cast<const RealType *>(c.weights),
    static_cast<const RealType *>(c.scale),
    c.avx512);
}

template <typename TInputImage, typename TOutputImage>
void
ColorDistanceGradientFilter<TInputImage, TOutputImage>::DynamicThreadedGenerateData(
  const OutputImageRegionType & outputRegionForThread)
{
  OutputImageType * output = this->GetOutput();
  if (outputRegionForThread.GetNumberOfPixels() == 0)
  {
    return;
  }
  TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());
  const LineContext context = this->MakeLineContext(outputRegionForThread);
  OutputPixelType * outBuffer = output->GetBufferPointer();

  // An output larger than the caches goes to memory with streaming stores, which write whole
  // 64-byte lines without first reading them: on AVX-512 each line is computed into a buffer that
  // stays in the first-level cache and copied from there (StreamingLineWriter), so that no line is
  // written by both kinds of store. A small output is stored normally, to stay in the cache for
  // the filter after this one.
  const bool stream = context.avx512 && output->GetRequestedRegion().GetNumberOfPixels() * sizeof(OutputPixelType) >
                                          ColorVolumeDetail::StreamingStoreBytes;
#if ITK_COLORVOLUME_DISPATCH
  std::unique_ptr<ColorVolumeDetail::StreamingLineWriter> writer;
  if (stream)
  {
    writer = std::make_unique<ColorVolumeDetail::StreamingLineWriter>(sizeof(OutputPixelType));
  }
#endif
  const IndexValueType x0 = context.x0, x1 = context.x1;
  const auto row = [&](const OutputIndexType & index) {
    OutputPixelType * out = outBuffer + output->ComputeOffset(index);
#if ITK_COLORVOLUME_DISPATCH
    if (stream)
    {
      writer->Write(out, size_t(x1 - x0 + 1), [&](size_t first, size_t count, OutputPixelType * to) {
        ComputeLine(context, index, x0 + IndexValueType(first), x0 + IndexValueType(first + count) - 1, to);
      });
      return;
    }
#endif
    ComputeLine(context, index, x0, x1, out);
  };

  const SizeValueType lineLength = outputRegionForThread.GetSize(0);
  if constexpr (ImageDimension == 3)
  {
    // Bands of rows (about 96 KB of input each, 4 to 64 rows) through every slice: a row is read
    // as the z - 1, z and z + 1 neighbour of rows a band apart (three bands in cache) rather
    // than a whole slice apart.
    const IndexValueType rowBytes = static_cast<IndexValueType>(lineLength * sizeof(InputPixelType));
    const IndexValueType Band =
      std::min<IndexValueType>(64, std::max<IndexValueType>(4, 98304 / std::max<IndexValueType>(rowBytes, 1)));
    const IndexValueType y0 = outputRegionForThread.GetIndex(1);
    const IndexValueType y1 = y0 + static_cast<IndexValueType>(outputRegionForThread.GetSize(1));
    const IndexValueType z0 = outputRegionForThread.GetIndex(2);
    const IndexValueType z1 = z0 + static_cast<IndexValueType>(outputRegionForThread.GetSize(2));
    for (IndexValueType band = y0; band < y1; band += Band)
    {
      for (IndexValueType z = z0; z < z1; ++z)
      {
        for (IndexValueType y = band; y < std::min(band + Band, y1); ++y)
        {
          row(OutputIndexType{ { x0, y, z } });
        }
        progress.Completed(lineLength * SizeValueType(std::min(band + Band, y1) - band));
      }
    }
  }
  else
  {
    ImageScanlineIterator<OutputImageType> it(output, outputRegionForThread);
    while (!it.IsAtEnd())
    {
      row(it.GetIndex());
      it.NextLine();
      progress.Completed(lineLength);
    }
  }
#if ITK_COLORVOLUME_DISPATCH
  if (stream)
  {
    _mm_sfence(); // the streamed lines are visible before the threads join
  }
#endif
}

template <typename TInputImage, typename TOutputImage>
void
ColorDistanceGradientFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "ChannelWeights: " << m_ChannelWeights << std::endl;
  os << indent << "UseImageSpacing: " << (m_UseImageSpacing ? "On" : "Off") << std::endl;
}

} // end namespace itk

#endif
