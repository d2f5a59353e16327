/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicFeatureImageFilter_hxx
#define itkPhotographicFeatureImageFilter_hxx

#include "itkImageAlgorithm.h"
#include "itkImageRegionSplitterSlowDimension.h"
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
unsigned int
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::GetNumberOfSlabs(
  const typename TOutputImage::RegionType & region) const
{
  constexpr double BytesPerVoxel = 32.0; // L*u*v* 12, gradient 12 (3-D), feature and opacity 4 each
  constexpr SizeValueType MinimumSlices = 8;
  const double bytes = double(region.GetNumberOfPixels()) * BytesPerVoxel;
  if (m_MaximumIntermediateBytes == 0 || bytes <= double(m_MaximumIntermediateBytes))
  {
    return 1;
  }
  const SizeValueType slices = region.GetSize(ImageDimension - 1);
  const double wanted = std::ceil(bytes / double(m_MaximumIntermediateBytes));
  return static_cast<unsigned int>(std::max<double>(1.0, std::min(wanted, double(slices / MinimumSlices))));
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::RunIntoOutput(ImageSource<TOutputImage> * last,
                                                                         unsigned int slabs)
{
  ColorVolumeDetail::ResetMiniPipelineOnFailure(last, [&] { this->RunMiniPipeline(last, slabs); });
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::RunMiniPipeline(ImageSource<TOutputImage> * last,
                                                                           unsigned int slabs)
{
  if (slabs > 1)
  {
    this->RunSlabsIntoOutput(last, slabs);
    return;
  }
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
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::RunSlabsIntoOutput(ImageSource<TOutputImage> * last,
                                                                              unsigned int slabs)
{
  // Slab by slab along the last axis (ITK's StreamingImageFilter's way): each slab's request
  // runs the mini-pipeline over that slab and the halo its stencils need, into the stages' own
  // slab-sized buffers, and is copied into the output.
  TOutputImage * output = this->GetOutput();
  const OutputRegionType region = output->GetRequestedRegion();
  output->SetBufferedRegion(region);
  output->Allocate();
  GradientImageType * gradientOutput = m_ProduceGradient ? this->GetGradientOutput() : nullptr;
  if (gradientOutput)
  {
    gradientOutput->SetBufferedRegion(region);
    gradientOutput->Allocate();
  }
  auto splitter = ImageRegionSplitterSlowDimension::New();
  const unsigned int pieces = splitter->GetNumberOfSplits(region, slabs);
  TOutputImage * piece = last->GetOutput();
  last->Modified(); // run even when only a parameter of this filter changed
  piece->UpdateOutputInformation();
  for (unsigned int i = 0; i < pieces; ++i)
  {
    OutputRegionType slab = region;
    splitter->GetSplit(i, pieces, slab);
    piece->SetRequestedRegion(slab);
    piece->PropagateRequestedRegion();
    piece->UpdateOutputData();
    ImageAlgorithm::Copy(piece, output, slab, slab);
    if (gradientOutput)
    {
      ImageAlgorithm::Copy(m_Pipeline.GetGradientSource()->GetOutput(), gradientOutput, slab, slab);
    }
  }
  this->UpdateProgress(1.0f);
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::GenerateData()
{
  auto progress = ProgressAccumulator::New();
  progress->SetMiniPipelineFilter(this);
  const unsigned int slabs = this->GetNumberOfSlabs(this->GetOutput()->GetRequestedRegion());
  this->RunIntoOutput(this->ConnectFeature(progress, 1.0f / float(slabs)), slabs);
}

template <typename TInputImage, typename TOutputImage>
void
PhotographicFeatureImageFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "TransferFunction: " << m_TransferFunction << std::endl;
  os << indent << "Profile: " << m_Profile << std::endl;
  os << indent << "ProduceGradient: " << (m_ProduceGradient ? "On" : "Off") << std::endl;
  os << indent << "MaximumIntermediateBytes: " << m_MaximumIntermediateBytes << std::endl;
}
} // end namespace itk

#endif
