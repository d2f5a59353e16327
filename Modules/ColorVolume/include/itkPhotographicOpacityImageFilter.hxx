/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicOpacityImageFilter_hxx
#define itkPhotographicOpacityImageFilter_hxx

#include "itkPhotographicOpacityImageFilter.h"

namespace itk
{
template <typename TInputImage, typename TOutputImage>
PhotographicOpacityImageFilter<TInputImage, TOutputImage>::PhotographicOpacityImageFilter()
  : m_Transfer(TransferFilterType::New()), m_Suppression(SuppressionFilterType::New())
{}

template <typename TInputImage, typename TOutputImage>
void
PhotographicOpacityImageFilter<TInputImage, TOutputImage>::VerifyPreconditions() ITKv5_CONST
{
  Superclass::VerifyPreconditions();
  const double scale = this->GetScale();
  if (!(std::isfinite(scale) && scale >= 0.0))
  {
    itkExceptionMacro(<< "Scale must be finite and >= 0, got " << scale);
  }
  if (!(std::isfinite(m_Exponent) && m_Exponent > 0.0))
  {
    itkExceptionMacro(<< "Exponent must be finite and > 0, got " << m_Exponent);
  }
  if (m_SuppressBackground && !(std::isfinite(m_BackgroundTolerance) && m_BackgroundTolerance >= 0.0))
  {
    itkExceptionMacro(<< "BackgroundTolerance (dE*uv) must be finite and >= 0, got " << m_BackgroundTolerance);
  }
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicOpacityImageFilter<TInputImage, TOutputImage>::GenerateData()
{
  auto progress = ProgressAccumulator::New();
  progress->SetMiniPipelineFilter(this);
  const ThreadIdType workUnits = this->GetNumberOfWorkUnits();
  // Slab by slab for a large region (Superclass::GetNumberOfSlabs): each slab's run adds the
  // filters' weights again.
  const unsigned int slabs = this->GetNumberOfSlabs(this->GetOutput()->GetRequestedRegion());
  const float share = 1.0f / float(slabs);
  m_Transfer->SetInput(this->ConnectFeature(progress, 0.8f * share)->GetOutput());
  m_Transfer->SetScale(this->GetScale());
  m_Transfer->SetExponent(m_Exponent);
  m_Transfer->SetNumberOfWorkUnits(workUnits);
  if (!m_SuppressBackground)
  {
    progress->RegisterInternalFilter(m_Transfer, 0.2f * share);
    this->RunIntoOutput(m_Transfer, slabs);
    return;
  }
  // The L*u*v* is requested by both the suppression (the output's region) and, for L*u*v*
  // gradients, the gradient (padded): the suppression asks first, so the gradient's larger
  // request is the one the L*u*v* filter computes.
  m_Suppression->SetLuvImage(this->GetLuvFilter()->GetOutput());
  m_Suppression->SetOpacityImage(m_Transfer->GetOutput());
  m_Suppression->SetBackgroundColor(m_BackgroundColor);
  m_Suppression->SetTolerance(m_BackgroundTolerance);
  m_Suppression->SetNumberOfWorkUnits(workUnits);
  progress->RegisterInternalFilter(m_Transfer, 0.1f * share);
  progress->RegisterInternalFilter(m_Suppression, 0.1f * share);
  this->RunIntoOutput(m_Suppression, slabs);
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicOpacityImageFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Scale: " << this->GetScale() << (m_UseDefaultScale ? " (the transfer function's default)" : "")
     << std::endl;
  os << indent << "Exponent: " << m_Exponent << std::endl;
  os << indent << "SuppressBackground: " << (m_SuppressBackground ? "On" : "Off") << std::endl;
  os << indent << "BackgroundColor (L*u*v*): " << m_BackgroundColor << std::endl;
  os << indent << "BackgroundTolerance: " << m_BackgroundTolerance << std::endl;
}
} // end namespace itk

#endif
