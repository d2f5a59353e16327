/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicFeatureImageFilter_h
#define itkPhotographicFeatureImageFilter_h

#include "itkColorVolumeImageFilter.h"
#include "itkImageAlgorithm.h"
#include "itkPhotographicFeaturePipeline.h"

namespace itk
{
/** \class PhotographicFeatureImageFilter
 * \brief The feature a photographic opacity is derived from, by transfer function: an L*, u* or
 * v* component through its fixed window (section 6.1), the RGB or L*u*v* color distance gradient
 * magnitude (eq. 14/15) or one of the gradient dot products (eq. 16-18), in one filter.
 *
 * A composite of the toolkit's filters (RGBToLuvImageFilter, ComponentOpacityImageFilter,
 * ColorDistanceGradientFilter, ITK's VectorMagnitudeImageFilter, GradientDotOpacityFilter): the
 * same bits as that pipeline written out. Input: RGB pixels as RGBToLuvImageFilter takes them;
 * output float (or double), unbounded for the gradient functions (PhotographicOpacityImageFilter
 * adds eq. 13). The input's requested region is the output's padded by the stencil the function
 * needs (0, 1 or 2 voxels), so the filter streams.
 *
 * With ProduceGradient on, the second output (GetGradientOutput) holds the color distance
 * gradient the feature was computed from, over the output's requested region; the component
 * functions have no gradient (Update() then throws).
 *
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage = Image<float, TInputImage::ImageDimension>>
class ITK_TEMPLATE_EXPORT PhotographicFeatureImageFilter
  : public ColorVolumeImageFilter<ImageToImageFilter<TInputImage, TOutputImage>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(PhotographicFeatureImageFilter);

  using Self = PhotographicFeatureImageFilter;
  using Superclass = ColorVolumeImageFilter<ImageToImageFilter<TInputImage, TOutputImage>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(PhotographicFeatureImageFilter, ImageToImageFilter);

  static constexpr unsigned int ImageDimension = TInputImage::ImageDimension;
  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using PipelineType = PhotographicDetail::FeaturePipeline<TInputImage, TOutputImage>;
  using GradientImageType = typename PipelineType::GradientImageType;
  using TransferFunctionEnum = PhotographicTransferFunctionEnums::TransferFunction;

  /** The transfer function (default LuvGradient, eq. 15). */
  itkSetEnumMacro(TransferFunction, TransferFunctionEnum);
  itkGetEnumMacro(TransferFunction, TransferFunctionEnum);
  /** Sets the transfer function by its name (PhotographicTransferFunction::Names()); an unknown
   * name throws, listing the names. */
  void
  SetTransferFunctionByName(const std::string & name);

  /** The RGB color space of the L*u*v* conversion and the component windows (default sRGB). */
  itkSetMacro(Profile, ColorProfile);
  itkGetConstReferenceMacro(Profile, ColorProfile);
  /** Whether the second output holds the color distance gradient (default off). */
  itkSetMacro(ProduceGradient, bool);
  itkGetConstMacro(ProduceGradient, bool);
  itkBooleanMacro(ProduceGradient);

  GradientImageType *
  GetGradientOutput()
  {
    return itkDynamicCastInDebugMode<GradientImageType *>(this->ProcessObject::GetOutput(1));
  }

protected:
  PhotographicFeatureImageFilter();
  ~PhotographicFeatureImageFilter() override = default;

  DataObject::Pointer
  MakeOutput(ProcessObject::DataObjectPointerArraySizeType index) override;
  void
  VerifyPreconditions() ITKv5_CONST override;
  void
  GenerateInputRequestedRegion() override;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  /** Wires the feature's mini-pipeline on the input (registering its filters with \a progress,
   * sharing \a weight of it) and returns the filter whose output is the feature. */
  ImageSource<TOutputImage> *
  ConnectFeature(ProgressAccumulator * progress, float weight);
  /** Runs \a last, the mini-pipeline's last filter, into this filter's output, then copies the
   * gradient into the second output when ProduceGradient is on. */
  void
  RunIntoOutput(ImageSource<TOutputImage> * last);
  /** The L*u*v* filter of the mini-pipeline (after ConnectFeature). */
  typename PipelineType::LuvFilterType *
  GetLuvFilter() const
  {
    return m_Pipeline.GetLuvFilter();
  }

private:
  TransferFunctionEnum m_TransferFunction{ TransferFunctionEnum::LuvGradient };
  ColorProfile m_Profile{ ColorProfile::SRGB() };
  bool m_ProduceGradient{ false };
  PipelineType m_Pipeline;
};

namespace PhotographicDetail
{
/** Copies \a region of \a source into \a destination, allocated over that region. */
template <typename TImage>
void
CopyRegion(const TImage * source, const typename TImage::RegionType & region, TImage * destination)
{
  destination->SetBufferedRegion(region);
  destination->Allocate();
  ImageAlgorithm::Copy(source, destination, region, region);
}
} // namespace PhotographicDetail
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkPhotographicFeatureImageFilter.hxx"
#endif

#endif
