/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorDistanceGradientFilter_hxx
#define itkColorDistanceGradientFilter_hxx

#include "itkColorDistanceGradientFilter.h"
#include "itkColorVolumeMath.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkImageScanlineIterator.h"
#include "itkNeighborhoodAlgorithm.h"
#include "itkTotalProgressReporter.h"

#include <cmath>
#include <type_traits>

namespace itk
{
namespace ColorVolumeDetail
{
/** Component c of a pixel, as \a TReal: FixedArray-like pixels are indexed, scalars are themselves. */
template <typename TReal, typename TPixel>
ITK_COLORVOLUME_ALWAYS_INLINE TReal
Component(const TPixel & p, unsigned int c)
{
  if constexpr (std::is_arithmetic<TPixel>::value)
  {
    (void)c;
    return static_cast<TReal>(p);
  }
  else
  {
    return static_cast<TReal>(p[c]);
  }
}

/** A weighted component difference, or 0 where it is not finite (non-finite input, or finite input
 * whose difference overflows): a non-finite voxel adds no edge. Integer input needs no test. */
template <typename TReal, typename TPixel>
ITK_COLORVOLUME_ALWAYS_INLINE TReal
FiniteDifference(const TPixel & a, const TPixel & b, unsigned int c, TReal weight)
{
  const TReal d = (Component<TReal>(a, c) - Component<TReal>(b, c)) * weight;
  if constexpr (std::is_floating_point<typename NumericTraits<TPixel>::ValueType>::value)
  {
    return std::abs(d) <= NumericTraits<TReal>::max() ? d : TReal(0); // false for NaN
  }
  else
  {
    return d;
  }
}

/** |W (a - b)|, saturated at the type's maximum (infinite only when finite differences overflow
 * when squared): the one distance of the interior and the boundary faces. */
template <typename TReal, unsigned int VComponents, typename TPixel>
ITK_COLORVOLUME_ALWAYS_INLINE TReal
ColorDistance(const TPixel & a, const TPixel & b, const TReal * weights)
{
  TReal acc = 0;
  for (unsigned int c = 0; c < VComponents; ++c)
  {
    const TReal d = FiniteDifference<TReal>(a, b, c, weights[c]);
    acc += d * d;
  }
  const TReal m = std::sqrt(acc);
  return m <= NumericTraits<TReal>::max() ? m : NumericTraits<TReal>::max();
}

/** The interior of one scanline: out[i][k] = scale[k] |W (in[i + s_k] - in[i - s_k])| for the n
 * pixels, every neighbour buffered. A plain loop that vectorises (dispatched below). */
template <typename TReal,
          unsigned int VDimension,
          unsigned int VComponents,
          typename TInputPixel,
          typename TOutputPixel>
ITK_COLORVOLUME_ALWAYS_INLINE void
ColorDistanceGradientLine(const TInputPixel * in,
                          TOutputPixel * out,
                          size_t n,
                          const OffsetValueType * strides,
                          const TReal * weights,
                          const TReal * scale)
{
  for (size_t i = 0; i < n; ++i)
  {
    for (unsigned int k = 0; k < VDimension; ++k)
    {
      const TInputPixel & a = in[OffsetValueType(i) + strides[k]];
      const TInputPixel & b = in[OffsetValueType(i) - strides[k]];
      out[i][k] =
        static_cast<typename TOutputPixel::ValueType>(ColorDistance<TReal, VComponents>(a, b, weights) * scale[k]);
    }
  }
}

/** ColorDistanceGradientLine for ColorVolumeMath::Dispatch. */
template <typename TReal, unsigned int VDimension, unsigned int VComponents>
struct ColorDistanceGradientLineKernel
{
  template <typename TInputPixel, typename TOutputPixel>
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const TInputPixel * in,
      TOutputPixel * out,
      size_t n,
      const OffsetValueType * strides,
      const TReal * weights,
      const TReal * scale)
  {
    ColorDistanceGradientLine<TReal, VDimension, VComponents>(in, out, n, strides, weights, scale);
  }
};
} // namespace ColorVolumeDetail

template <typename TInputImage, typename TOutputImage>
ColorDistanceGradientFilter<TInputImage, TOutputImage>::ColorDistanceGradientFilter()
{
  this->DynamicMultiThreadingOn();
  this->ThreaderUpdateProgressOff();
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
void
ColorDistanceGradientFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  ColorVolumeDetail::VerifyInputNotEmpty(this);
  ColorVolumeDetail::PadAndCropRequestedRegion(
    const_cast<InputImageType *>(this->GetInput()), this->GetOutput()->GetRequestedRegion(), 1);
}

template <typename TInputImage, typename TOutputImage>
void
ColorDistanceGradientFilter<TInputImage, TOutputImage>::DynamicThreadedGenerateData(
  const OutputImageRegionType & outputRegionForThread)
{
  const InputImageType * input = this->GetInput();
  OutputImageType * output = this->GetOutput();
  if (outputRegionForThread.GetNumberOfPixels() == 0)
  {
    return;
  }
  TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());

  RealType weights[NumberOfComponents];
  for (unsigned int c = 0; c < NumberOfComponents; ++c)
  {
    weights[c] = static_cast<RealType>(m_ChannelWeights[c]);
  }
  RealType scale[ImageDimension];
  for (unsigned int k = 0; k < ImageDimension; ++k)
  {
    scale[k] = m_UseImageSpacing ? static_cast<RealType>(1.0 / (2.0 * input->GetSpacing()[k])) : RealType(1);
  }
  const auto distance = [&weights](const InputPixelType & a, const InputPixelType & b) {
    return ColorVolumeDetail::ColorDistance<RealType, NumberOfComponents>(a, b, static_cast<const RealType *>(weights));
  };

  using FaceCalculatorType = NeighborhoodAlgorithm::ImageBoundaryFacesCalculator<InputImageType>;
  typename InputImageType::SizeType radius;
  radius.Fill(1);
  const auto faces = FaceCalculatorType::Compute(*input, outputRegionForThread, radius);

  // Interior: every neighbour is buffered, walk scanlines with raw offsets.
  const OutputImageRegionType & interior = faces.GetNonBoundaryRegion();
  if (interior.GetNumberOfPixels() > 0)
  {
    const auto & offsetTable = input->GetOffsetTable();
    OffsetValueType strides[ImageDimension];
    const InputPixelType * inBuffer = input->GetBufferPointer();
    OutputPixelType * outBuffer = output->GetBufferPointer();
    for (unsigned int k = 0; k < ImageDimension; ++k)
    {
      strides[k] = offsetTable[k];
    }
    const SizeValueType n = interior.GetSize(0);
    ImageScanlineIterator<OutputImageType> it(output, interior);
    while (!it.IsAtEnd())
    {
      const typename OutputImageType::IndexType index = it.GetIndex();
      const InputPixelType * in = inBuffer + input->ComputeOffset(index);
      OutputPixelType * out = outBuffer + output->ComputeOffset(index);
      ColorVolumeMath::Dispatch<
        ColorVolumeDetail::ColorDistanceGradientLineKernel<RealType, ImageDimension, NumberOfComponents>>(
        in,
        out,
        size_t(n),
        static_cast<const OffsetValueType *>(strides),
        static_cast<const RealType *>(weights),
        static_cast<const RealType *>(scale));
      it.NextLine();
      progress.Completed(n);
    }
  }

  // Faces: neighbours outside the buffered region are clamped to it (zero-flux Neumann; the
  // buffered region reaches the largest region wherever a face lies on the image boundary).
  const auto & buffered = input->GetBufferedRegion();
  for (const auto & face : faces.GetBoundaryFaces())
  {
    ImageRegionIteratorWithIndex<OutputImageType> it(output, face);
    for (; !it.IsAtEnd(); ++it)
    {
      const typename OutputImageType::IndexType index = it.GetIndex();
      OutputPixelType value;
      for (unsigned int k = 0; k < ImageDimension; ++k)
      {
        typename InputImageType::IndexType lo = index, hi = index;
        const IndexValueType first = buffered.GetIndex(k);
        const IndexValueType last = first + static_cast<IndexValueType>(buffered.GetSize(k)) - 1;
        lo[k] = std::max(index[k] - 1, first);
        hi[k] = std::min(index[k] + 1, last);
        value[k] = distance(input->GetPixel(hi), input->GetPixel(lo)) * scale[k];
      }
      it.Set(value);
    }
    progress.Completed(face.GetNumberOfPixels());
  }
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
