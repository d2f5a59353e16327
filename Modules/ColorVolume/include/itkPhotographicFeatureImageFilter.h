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
 * The mini-pipeline's images (L*u*v*, gradient, feature: about 32 bytes per voxel) are held for
 * at most MaximumIntermediateBytes (default 256 MiB): a larger requested region is computed slab
 * by slab along the last axis (slabs of at least 8 slices), each slab with the halo its stencils
 * need, into the output, so that an update of a whole large volume never holds full-size
 * intermediates. The values are the same for any slab count, thread count and stream division.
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

  /** The bytes of intermediate images an update holds at most before it computes slab by slab
   * (0: always in one piece). */
  itkSetMacro(MaximumIntermediateBytes, SizeValueType);
  itkGetConstMacro(MaximumIntermediateBytes, SizeValueType);

  /** The number of slabs an update of \a region takes (1: one piece). */
  unsigned int
  GetNumberOfSlabs(const typename TOutputImage::RegionType & region) const;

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
  /** Runs \a last, the mini-pipeline's last filter, into this filter's output (in \a slabs
   * slabs along the last axis), and copies the gradient into the second output when
   * ProduceGradient is on. Filters registered with the progress accumulator take 1 / slabs of
   * their weight (each slab's run adds it again). An abort or a failure resets the
   * mini-pipeline before it propagates, so that the next update runs it again whole. */
  void
  RunIntoOutput(ImageSource<TOutputImage> * last, unsigned int slabs = 1);
  /** RunIntoOutput without the reset. */
  void
  RunMiniPipeline(ImageSource<TOutputImage> * last, unsigned int slabs);
  /** RunIntoOutput in \a slabs > 1 slabs. */
  void
  RunSlabsIntoOutput(ImageSource<TOutputImage> * last, unsigned int slabs);
  using OutputRegionType = typename TOutputImage::RegionType;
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
  SizeValueType m_MaximumIntermediateBytes{ SizeValueType(256) << 20 };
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
