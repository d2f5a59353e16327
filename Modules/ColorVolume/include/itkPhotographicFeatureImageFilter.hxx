/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicFeatureImageFilter_hxx
#define itkPhotographicFeatureImageFilter_hxx

#include "itkImageAlgorithm.h"
#include "itkPhotographicFeatureImageFilter.h"

namespace itk
{
template <typename TInputImage, typename TOutputImage>
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::PhotographicFeatureImageFilter()
{
  this->SetNumberOfRequiredOutputs(2);
  this->SetNthOutput(1, this->MakeOutput(1));
}

template <typename TInputImage, typename TOutputImage>
DataObject::Pointer
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::MakeOutput(
  ProcessObject::DataObjectPointerArraySizeType index)
{
  if (index == 1)
  {
    return GradientImageType::New().GetPointer();
  }
  return Superclass::MakeOutput(index);
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::SetTransferFunctionByName(const std::string & name)
{
  TransferFunctionEnum tf;
  if (!PhotographicTransferFunction::FromName(name, tf))
  {
    std::string list;
    for (const auto & n : PhotographicTransferFunction::Names())
    {
      list += (list.empty() ? "" : ", ") + n;
    }
    itkExceptionMacro(<< "TransferFunction must be one of " << list << ", got '" << name << "'");
  }
  this->SetTransferFunction(tf);
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::VerifyPreconditions() ITKv5_CONST
{
  Superclass::VerifyPreconditions();
  if (m_ProduceGradient && !PhotographicTransferFunction::UsesGradient(m_TransferFunction))
  {
    itkExceptionMacro(<< "ProduceGradient needs a gradient transfer function, not " << m_TransferFunction);
  }
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  this->SetInputRadius(PhotographicTransferFunction::StencilRadius(m_TransferFunction));
  Superclass::GenerateInputRequestedRegion();
}

template <typename TInputImage, typename TOutputImage>
ImageSource<TOutputImage> *
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::ConnectFeature(ProgressAccumulator * progress, float weight)
{
  m_Pipeline.Connect(this->GetInput(), m_TransferFunction, m_Profile, this->GetNumberOfWorkUnits(), progress, weight);
  return m_Pipeline.GetFeatureSource();
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::RunIntoOutput(ImageSource<TOutputImage> * last)
{
  // The last filter writes into this filter's output: it must run even when its own inputs and
  // parameters did not change (this filter may run for a parameter it does not see).
  last->GraftOutput(this->GetOutput());
  last->Modified();
  last->Update();
  this->GraftOutput(last->GetOutput());
  if (m_ProduceGradient)
  {
    PhotographicDetail::CopyRegion(
      m_Pipeline.GetGradientSource()->GetOutput(), this->GetOutput()->GetRequestedRegion(), this->GetGradientOutput());
  }
  // The internal filters' last progress reports may come from worker threads that observers
  // never see: report the end from here.
  this->UpdateProgress(1.0f);
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::GenerateData()
{
  auto progress = ProgressAccumulator::New();
  progress->SetMiniPipelineFilter(this);
  this->RunIntoOutput(this->ConnectFeature(progress, 1.0f));
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "TransferFunction: " << m_TransferFunction << std::endl;
  os << indent << "Profile: " << m_Profile << std::endl;
  os << indent << "ProduceGradient: " << (m_ProduceGradient ? "On" : "Off") << std::endl;
}
} // end namespace itk

#endif
