/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicFeaturePipeline_h
#define itkPhotographicFeaturePipeline_h

#include "itkColorDistanceGradientFilter.h"
#include "itkComponentOpacityImageFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkPhotographicTransferFunction.h"
#include "itkProgressAccumulator.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkVectorMagnitudeImageFilter.h"

#include <initializer_list>

namespace itk
{
namespace PhotographicDetail
{
/** The mini-pipeline of a photographic feature (PhotographicFeatureImageFilter,
 * PhotographicOpacityImageFilter): RGB -> L*u*v* -> component window, or -> RGB or L*u*v* color
 * distance gradient -> magnitude (eq. 14/15) or dot products (eq. 16-18). The filters are made once
 * and rewired by Connect; only those the transfer function needs run. */
template <typename TInputImage, typename TFeatureImage>
class FeaturePipeline
{
public:
  static constexpr unsigned int ImageDimension = TInputImage::ImageDimension;
  using LuvImageType = Image<Vector<float, 3>, ImageDimension>;
  using GradientImageType = Image<Vector<float, ImageDimension>, ImageDimension>;
  using TransferFunctionEnum = PhotographicTransferFunctionEnums::TransferFunction;
  using LuvFilterType = RGBToLuvImageFilter<TInputImage, LuvImageType>;
  using ComponentFilterType = ComponentOpacityImageFilter<LuvImageType, TFeatureImage>;
  using RGBGradientFilterType = ColorDistanceGradientFilter<TInputImage, GradientImageType>;
  using LuvGradientFilterType = ColorDistanceGradientFilter<LuvImageType, GradientImageType>;
  using MagnitudeFilterType = VectorMagnitudeImageFilter<GradientImageType, TFeatureImage>;
  using DotFilterType = GradientDotOpacityFilter<GradientImageType, TFeatureImage>;

  FeaturePipeline()
    : m_Luv(LuvFilterType::New()), m_Component(ComponentFilterType::New()), m_RGBGradient(RGBGradientFilterType::New()),
      m_LuvGradient(LuvGradientFilterType::New()), m_Magnitude(MagnitudeFilterType::New()), m_Dot(DotFilterType::New())
  {
    m_Component->SetInput(m_Luv->GetOutput());
    m_LuvGradient->SetInput(m_Luv->GetOutput());
  }

  /** Wires the pipeline for \a tf on \a input (L*u*v* in \a profile), each filter with
   * \a workUnits work units, and registers the filters that run with \a progress, sharing
   * \a weight of it. */
  void
  Connect(const TInputImage * input,
          TransferFunctionEnum tf,
          const ColorProfile & profile,
          ThreadIdType workUnits,
          ProgressAccumulator * progress,
          float weight)
  {
    namespace P = PhotographicTransferFunction;
    m_TransferFunction = tf;
    m_Luv->SetInput(input);
    m_Luv->SetProfile(profile);
    m_RGBGradient->SetInput(input);
    for (ProcessObject * filter :
         std::initializer_list<ProcessObject *>{ m_Luv, m_Component, m_RGBGradient, m_LuvGradient, m_Magnitude, m_Dot })
    {
      filter->SetNumberOfWorkUnits(workUnits);
    }
    if (!P::UsesGradient(tf))
    {
      m_Component->SetComponent(tf == TransferFunctionEnum::L ? 0 : (tf == TransferFunctionEnum::U ? 1 : 2));
      m_Component->SetWindowToProfileGamut(profile);
      this->Register(progress, weight, { m_Luv, m_Component });
      return;
    }
    ImageSource<GradientImageType> * gradient = this->GetGradientSource();
    if (P::UsesDotProducts(tf))
    {
      using Mode = GradientDotOpacityFilterEnums::Mode;
      const unsigned int equation = P::DotEquation(tf);
      m_Dot->SetMode(equation == 16 ? Mode::AngularDifference
                                    : (equation == 17 ? Mode::WeightedAngularDifference : Mode::WeightedAlignment));
      m_Dot->SetInput(gradient->GetOutput());
    }
    else
    {
      m_Magnitude->SetInput(gradient->GetOutput());
    }
    if (P::UsesRGBGradient(tf))
    {
      this->Register(progress, weight, { gradient, this->GetFeatureSource() });
    }
    else
    {
      this->Register(progress, weight, { m_Luv, gradient, this->GetFeatureSource() });
    }
  }

  /** The filter whose output is the feature. */
  ImageSource<TFeatureImage> *
  GetFeatureSource() const
  {
    namespace P = PhotographicTransferFunction;
    if (!P::UsesGradient(m_TransferFunction))
    {
      return m_Component.GetPointer();
    }
    return P::UsesDotProducts(m_TransferFunction) ? static_cast<ImageSource<TFeatureImage> *>(m_Dot.GetPointer())
                                                  : static_cast<ImageSource<TFeatureImage> *>(m_Magnitude.GetPointer());
  }

  /** The color distance gradient the feature is computed from (null for the components). */
  ImageSource<GradientImageType> *
  GetGradientSource() const
  {
    namespace P = PhotographicTransferFunction;
    if (!P::UsesGradient(m_TransferFunction))
    {
      return nullptr;
    }
    return P::UsesRGBGradient(m_TransferFunction)
             ? static_cast<ImageSource<GradientImageType> *>(m_RGBGradient.GetPointer())
             : static_cast<ImageSource<GradientImageType> *>(m_LuvGradient.GetPointer());
  }

  LuvFilterType *
  GetLuvFilter() const
  {
    return m_Luv.GetPointer();
  }

private:
  void
  Register(ProgressAccumulator * progress, float weight, std::initializer_list<ProcessObject *> filters)
  {
    if (progress == nullptr)
    {
      return;
    }
    for (ProcessObject * filter : filters)
    {
      progress->RegisterInternalFilter(filter, weight / float(filters.size()));
    }
  }

  TransferFunctionEnum m_TransferFunction{ TransferFunctionEnum::LuvGradient };
  typename LuvFilterType::Pointer m_Luv;
  typename ComponentFilterType::Pointer m_Component;
  typename RGBGradientFilterType::Pointer m_RGBGradient;
  typename LuvGradientFilterType::Pointer m_LuvGradient;
  typename MagnitudeFilterType::Pointer m_Magnitude;
  typename DotFilterType::Pointer m_Dot;
};
} // namespace PhotographicDetail
} // end namespace itk

#endif
