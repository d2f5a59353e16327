/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRGBToLuvImageFilter_hxx
#define itkRGBToLuvImageFilter_hxx

#include "itkRGBToLuvImageFilter.h"
#include "itkImageScanlineIterator.h"
#include "itkTotalProgressReporter.h"

namespace itk
{

template <typename TInputImage, typename TOutputImage>
void
RGBToLuvImageFilter<TInputImage, TOutputImage>::VerifyPreconditions() ITKv5_CONST
{
  Superclass::VerifyPreconditions();
  std::string why;
  if (!m_Profile.IsValid(&why))
  {
    itkExceptionMacro(<< "Profile \"" << m_Profile.GetName() << "\" is invalid: " << why);
  }
}

template <typename TInputImage, typename TOutputImage>
void
RGBToLuvImageFilter<TInputImage, TOutputImage>::BeforeThreadedGenerateData()
{
  if (m_Functor.GetProfile() != m_Profile)
  {
    m_Functor.SetProfile(m_Profile);
  }
  // An output larger than the caches goes to memory with streaming stores: the kernels then write
  // each line without reading it first.
  m_Functor.SetStreamingStores(this->GetOutput()->GetRequestedRegion().GetNumberOfPixels() * sizeof(OutputPixelType) >
                               ColorVolumeDetail::StreamingStoreBytes);
}

template <typename TInputImage, typename TOutputImage>
void
RGBToLuvImageFilter<TInputImage, TOutputImage>::DynamicThreadedGenerateData(
  const OutputImageRegionType & outputRegionForThread)
{
  const SizeValueType lineLength = outputRegionForThread.GetSize(0);
  if (lineLength == 0)
  {
    return;
  }
  const InputImageType * input = this->GetInput();
  OutputImageType * output = this->GetOutput();
  TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());

  const InputPixelType * inBuffer = input->GetBufferPointer();
  OutputPixelType * outBuffer = output->GetBufferPointer();

  // Scanlines that follow each other in memory in both images (a region as wide as both buffers)
  // are converted as one run of up to about 2^20 pixels (progress and abort stay a few ms apart):
  // the kernel's set-up (its table and permutes in registers) then comes once per run instead of
  // once per line.
  const InputPixelType * runIn = nullptr;
  OutputPixelType * runOut = nullptr;
  size_t runLength = 0;
  ImageScanlineIterator<OutputImageType> it(output, outputRegionForThread);
  while (!it.IsAtEnd())
  {
    const typename OutputImageType::IndexType & index = it.GetIndex();
    const InputPixelType * in = inBuffer + input->ComputeOffset(index);
    OutputPixelType * out = outBuffer + output->ComputeOffset(index);
    const bool follows =
      runLength > 0 && runLength < (size_t(1) << 20) && in == runIn + runLength && out == runOut + runLength;
    if (!follows)
    {
      if (runLength > 0)
      {
        m_Functor.Convert(runIn, runOut, runLength);
        progress.Completed(runLength);
      }
      runIn = in;
      runOut = out;
      runLength = 0;
    }
    runLength += lineLength;
    it.NextLine();
  }
  m_Functor.Convert(runIn, runOut, runLength);
  progress.Completed(runLength);
}

template <typename TInputImage, typename TOutputImage>
void
RGBToLuvImageFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Profile: " << m_Profile << std::endl;
}

} // end namespace itk

#endif
