/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicOpacityImageFilter_h
#define itkPhotographicOpacityImageFilter_h

#include "itkBackgroundSuppressionImageFilter.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkColorVolumeOutputBufferRecycler.h"
#include "itkPhotographicFeatureImageFilter.h"
#include "itkPhotographicFusedOpacity.h"

namespace itk
{
/** \class PhotographicOpacityImageFilter
 * \brief Opacity for rendering a photographic volume, in one filter: the transfer function's
 * feature (PhotographicFeatureImageFilter: an L*, u* or v* component, a color distance gradient
 * magnitude, eq. 14/15, or a gradient dot product, eq. 16-18), eq. 13's
 * clamp((feature * Scale)^Exponent, 0, 1) (OpacityTransferImageFilter), and optionally the
 * embedding medium made transparent (BackgroundSuppressionImageFilter).
 *
 * What the command-line tool's --tf, --scale, --exponent and --background give, for a C++
 * pipeline, with the same bits as the filters written out. Scale defaults to the transfer
 * function's (PhotographicTransferFunction::DefaultScale) until SetScale is called;
 * SetScaleToDefault returns to it. TransferFunction, Profile, ProduceGradient and the gradient
 * output, streaming and threading are PhotographicFeatureImageFilter's.
 *
 * For the gradient functions of a 3-D image (and ProduceGradient off) the whole chain runs in one
 * pass over bands of the output held in cache (PhotographicDetail::FusedOpacity), with no
 * intermediate image: memory is the output's alone, and no stage's result goes through main
 * memory. Fused off runs the separate filters' mini-pipeline instead (slab by slab beyond
 * MaximumIntermediateBytes); both give the same bits.
 *
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage = Image<float, TInputImage::ImageDimension>>
class ITK_TEMPLATE_EXPORT PhotographicOpacityImageFilter
  : public PhotographicFeatureImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(PhotographicOpacityImageFilter);

  using Self = PhotographicOpacityImageFilter;
  using Superclass = PhotographicFeatureImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(PhotographicOpacityImageFilter, PhotographicFeatureImageFilter);

  static constexpr unsigned int ImageDimension = TInputImage::ImageDimension;
  using PipelineType = typename Superclass::PipelineType;
  using LuvImageType = typename PipelineType::LuvImageType;
  using TransferFunctionEnum = typename Superclass::TransferFunctionEnum;
  using TransferFilterType = OpacityTransferImageFilter<TOutputImage>;
  using SuppressionFilterType = BackgroundSuppressionImageFilter<LuvImageType, TOutputImage>;
  using LuvType = typename SuppressionFilterType::LuvType;

  /** eq. 13's scale (finite, >= 0). */
  void
  SetScale(double scale)
  {
    if (m_UseDefaultScale || scale != m_Scale)
    {
      m_Scale = scale;
      m_UseDefaultScale = false;
      this->Modified();
    }
  }
  /** Back to the transfer function's default scale. */
  void
  SetScaleToDefault()
  {
    if (!m_UseDefaultScale)
    {
      m_UseDefaultScale = true;
      this->Modified();
    }
  }
  /** The scale in use: the one set, or the transfer function's default. */
  double
  GetScale() const
  {
    return m_UseDefaultScale ? PhotographicTransferFunction::DefaultScale(this->GetTransferFunction()) : m_Scale;
  }
  /** eq. 13's exponent (finite, > 0; default 1). */
  itkSetMacro(Exponent, double);
  itkGetConstMacro(Exponent, double);

  /** Whether the gradient transfer functions of a 3-D image are computed in one pass, with no
   * intermediate image (PhotographicDetail::FusedOpacity; default on), or by the pipeline of
   * the separate filters. The same bits either way: off is for comparisons. ProduceGradient
   * always takes the pipeline. */
  itkSetMacro(Fused, bool);
  itkGetConstMacro(Fused, bool);
  itkBooleanMacro(Fused);

  /** Whether voxels of the background color become transparent (default off). */
  itkSetMacro(SuppressBackground, bool);
  itkGetConstMacro(SuppressBackground, bool);
  itkBooleanMacro(SuppressBackground);
  /** The background color in L*u*v* (default white, (100, 0, 0)), or as 8-bit sRGB. */
  itkSetMacro(BackgroundColor, LuvType);
  itkGetConstReferenceMacro(BackgroundColor, LuvType);
  void
  SetBackgroundRGB(const RGBPixel<unsigned char> & rgb)
  {
    this->SetBackgroundColor(SuppressionFilterType::FunctorType::LuvOf(rgb));
  }
  /** The medium as a model (EmbeddingMediumCalculator: a few L*u*v* clusters with their own
   * spread), in place of BackgroundColor and BackgroundTolerance when SuppressBackground is on;
   * null (the default) returns to them. */
  void
  SetMediumModel(std::shared_ptr<const EmbeddingMediumModel> medium)
  {
    if (medium != m_MediumModel)
    {
      m_MediumModel = std::move(medium);
      this->Modified();
    }
  }
  const std::shared_ptr<const EmbeddingMediumModel> &
  GetMediumModel() const
  {
    return m_MediumModel;
  }
  /** dE*uv within which a color is background (default 12). */
  itkSetMacro(BackgroundTolerance, double);
  itkGetConstMacro(BackgroundTolerance, double);

protected:
  PhotographicOpacityImageFilter();
  ~PhotographicOpacityImageFilter() override = default;

  void
  VerifyPreconditions() ITKv5_CONST override;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  double m_Scale{ 1.0 / 40.0 };
  bool m_UseDefaultScale{ true };
  /** The one-pass opacity (PhotographicDetail::FusedOpacity) into the output's requested region. */
  void
  GenerateFusedData();

  double m_Exponent{ 1.0 };
  bool m_Fused{ true };
  ColorVolumeDetail::OutputBufferRecycler<TOutputImage> m_OutputBuffer;
  bool m_SuppressBackground{ false };
  LuvType m_BackgroundColor{ MakeWhite() };
  double m_BackgroundTolerance{ 12.0 };
  std::shared_ptr<const EmbeddingMediumModel> m_MediumModel;
  typename TransferFilterType::Pointer m_Transfer;
  typename SuppressionFilterType::Pointer m_Suppression;

  static LuvType
  MakeWhite()
  {
    LuvType white;
    white[0] = 100.0;
    white[1] = 0.0;
    white[2] = 0.0;
    return white;
  }
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkPhotographicOpacityImageFilter.hxx"
#endif

#endif
