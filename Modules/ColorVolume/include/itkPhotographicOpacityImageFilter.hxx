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
  using FusedType = PhotographicDetail::FusedOpacity<TInputImage, TOutputImage>;
  if constexpr (FusedType::SupportsImages)
  {
    if (m_Fused && !this->GetProduceGradient() && FusedType::Computes(this->GetTransferFunction()))
    {
      this->GenerateFusedData();
      return;
    }
  }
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
  m_Suppression->SetMediumModel(m_MediumModel);
  m_Suppression->SetNumberOfWorkUnits(workUnits);
  progress->RegisterInternalFilter(m_Transfer, 0.1f * share);
  progress->RegisterInternalFilter(m_Suppression, 0.1f * share);
  this->RunIntoOutput(m_Suppression, slabs);
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicOpacityImageFilter<TInputImage, TOutputImage>::GenerateFusedData()
{
  using FusedType = PhotographicDetail::FusedOpacity<TInputImage, TOutputImage>;
  TOutputImage * output = this->GetOutput();
  m_OutputBuffer.Allocate(output);
  const typename TOutputImage::RegionType region = output->GetRequestedRegion();
  const typename FusedType::Settings settings{
    this->GetTransferFunction(), this->GetProfile(), this->GetScale(),      m_Exponent,
    m_SuppressBackground,        m_BackgroundColor,  m_BackgroundTolerance, m_MediumModel
  };
  const FusedType fused(this->GetInput(), output, settings);
  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  const auto work = [&](const typename TOutputImage::RegionType & piece) {
    TotalProgressReporter progress(this, region.GetNumberOfPixels());
    fused.Run(piece, progress);
  };
  // Work units cut along y (each walks its bands through every slice), not z: a cut along z
  // would convert two more slices and take two more slices' gradients on each side of it.
  if (region.GetSize(1) >= 32 * SizeValueType(this->GetNumberOfWorkUnits()))
  {
    threader->template ParallelizeImageRegionRestrictDirection<ImageDimension>(
      ImageDimension - 1, region, work, nullptr);
  }
  else
  {
    threader->template ParallelizeImageRegion<ImageDimension>(region, work, nullptr);
  }
  this->UpdateProgress(1.0f);
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicOpacityImageFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Scale: " << this->GetScale() << (m_UseDefaultScale ? " (the transfer function's default)" : "")
     << std::endl;
  os << indent << "Exponent: " << m_Exponent << std::endl;
  os << indent << "Fused: " << (m_Fused ? "On" : "Off") << std::endl;
  os << indent << "SuppressBackground: " << (m_SuppressBackground ? "On" : "Off") << std::endl;
  os << indent << "BackgroundColor (L*u*v*): " << m_BackgroundColor << std::endl;
  os << indent << "BackgroundTolerance: " << m_BackgroundTolerance << std::endl;
  os << indent << "MediumModel: " << (m_MediumModel ? m_MediumModel->Describe() : std::string("none")) << std::endl;
}
} // end namespace itk

#endif
