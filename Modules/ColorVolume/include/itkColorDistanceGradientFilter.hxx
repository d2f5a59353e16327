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
  c.interiorX0 = std::max(c.x0, c.firstIndex[0] + 1);
  c.interiorX1 = std::min(c.x1, c.lastIndex[0] - 1);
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
ColorDistanceGradientFilter<TInputImage, TOutputImage>::ComputeClampedVoxels(const LineContext & c,
                                                                             const InputPixelType * in,
                                                                             OffsetValueType * hiOffset,
                                                                             OffsetValueType * loOffset,
                                                                             IndexValueType from,
                                                                             IndexValueType to,
                                                                             IndexValueType xa,
                                                                             OutputPixelType * out)
{
  for (IndexValueType x = from; x <= to; ++x)
  {
    hiOffset[0] = x < c.lastIndex[0] ? 1 : 0;
    loOffset[0] = x > c.firstIndex[0] ? -1 : 0;
    const InputPixelType * p = in + (x - c.x0);
    OutputPixelType value;
    for (unsigned int k = 0; k < ImageDimension; ++k)
    {
      const RealType distance =
        ColorVolumeDetail::ColorDistance<RealType, NumberOfComponents>(p[hiOffset[k]], p[loOffset[k]], c.weights);
      value[k] = ColorVolumeDetail::ScaledDistance<RealType>(distance, c.scale[k]);
    }
    out[x - xa] = value;
  }
}

template <typename TInputImage, typename TOutputImage>
void
ColorDistanceGradientFilter<TInputImage, TOutputImage>::ComputeLine(const LineContext & c,
                                                                    const OutputIndexType & index,
                                                                    IndexValueType xa,
                                                                    IndexValueType xb,
                                                                    OutputPixelType * out)
{
  // Neighbours outside the buffered region are clamped to it (zero-flux Neumann; the buffered
  // region reaches the largest region wherever a voxel lies on the image boundary): along axes
  // 1..N-1 the clamped neighbours are the same for the whole line, so every voxel but the line's
  // two ends goes through the vectorised line kernel; the ends, clamped along axis 0, are computed
  // one by one (the AVX-512 kernel for 3-component float pixels clamps them itself).
  const InputPixelType * in = c.inBuffer + c.input->ComputeOffset(index);
  OffsetValueType hiOffset[ImageDimension], loOffset[ImageDimension];
  for (unsigned int k = 1; k < ImageDimension; ++k)
  {
    hiOffset[k] = index[k] < c.lastIndex[k] ? c.strides[k] : 0;
    loOffset[k] = index[k] > c.firstIndex[k] ? -c.strides[k] : 0;
  }
#if ITK_COLORVOLUME_DISPATCH
  if constexpr (ColorVolumeDetail::
                  UseInterleavedGradientKernel<ImageDimension, NumberOfComponents, InputPixelType, OutputPixelType>)
  {
    if (c.avx512 && xb - xa + 1 >= 16)
    {
      hiOffset[0] = 1;
      loOffset[0] = -1;
      ColorVolumeDetail::ColorDistanceGradientLine3DFloat3AVX512Any(in + (xa - c.x0),
                                                                    out,
                                                                    size_t(xb - xa + 1),
                                                                    static_cast<const OffsetValueType *>(hiOffset),
                                                                    static_cast<const OffsetValueType *>(loOffset),
                                                                    c.weights,
                                                                    c.scale,
                                                                    xa == c.firstIndex[0],
                                                                    xb == c.lastIndex[0]);
      return;
    }
  }
#endif
  const IndexValueType ia = std::max(xa, c.interiorX0);
  const IndexValueType ib = std::min(xb, c.interiorX1);
  if (ia > ib)
  {
    ComputeClampedVoxels(c, in, hiOffset, loOffset, xa, xb, xa, out);
    return;
  }
  ComputeClampedVoxels(c, in, hiOffset, loOffset, xa, ia - 1, xa, out);
  hiOffset[0] = 1;
  loOffset[0] = -1;
  ColorVolumeMath::Dispatch<
    ColorVolumeDetail::ColorDistanceGradientLineKernel<RealType, ImageDimension, NumberOfComponents>>(
    in + (ia - c.x0),
    out + (ia - xa),
    size_t(ib - ia + 1),
    static_cast<const OffsetValueType *>(hiOffset),
    static_cast<const OffsetValueType *>(loOffset),
    static_cast<const RealType *>(c.weights),
    static_cast<const RealType *>(c.scale));
  ComputeClampedVoxels(c, in, hiOffset, loOffset, ib + 1, xb, xa, out);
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
