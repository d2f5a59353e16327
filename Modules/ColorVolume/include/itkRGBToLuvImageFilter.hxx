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
RGBToLuvImageFilter<TInputImage, TOutputImage>::RGBToLuvImageFilter()
{
  this->DynamicMultiThreadingOn();
  this->ThreaderUpdateProgressOff();
}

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

  ImageScanlineIterator<OutputImageType> it(output, outputRegionForThread);
  while (!it.IsAtEnd())
  {
    const typename OutputImageType::IndexType & index = it.GetIndex();
    m_Functor.Convert(inBuffer + input->ComputeOffset(index), outBuffer + output->ComputeOffset(index), lineLength);
    it.NextLine();
    progress.Completed(lineLength);
  }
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
