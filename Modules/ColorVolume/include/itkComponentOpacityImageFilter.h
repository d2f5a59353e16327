/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkComponentOpacityImageFilter_h
#define itkComponentOpacityImageFilter_h

#include "itkColorVolumeImageFilter.h"
#include "itkVectorIndexSelectionCastImageFilter.h"
#include "itkIntensityWindowingImageFilter.h"
#include "itkProgressAccumulator.h"
#include "itkColorProfile.h"
#include "itkPixelTraits.h"

#include <cmath>

namespace itk
{
/** \class ComponentOpacityImageFilter
 * \brief Opacity from one color component through a fixed window (Ebert et al. 2002, section
 * 6.1, Fig. 2): opacity = clamp((C_k - WindowMinimum) / (WindowMaximum - WindowMinimum), 0, 1).
 *
 * A composite of two stock ITK filters: VectorIndexSelectionCastImageFilter picks component k
 * (Component: 0 = L*, 1 = u*, 2 = v* on RGBToLuvImageFilter's output) and
 * IntensityWindowingImageFilter maps the window to [0, 1].
 *
 * The window is fixed and documented, never the data's own min/max (which would make streamed
 * tiles disagree and renderings of different volumes incomparable):
 * - L*: [0, 100] (the default);
 * - u*, v*: the profile's gamut range, ColorProfile::ComputeLuvGamutRange() (for sRGB:
 *   u* in [-85, 177], v* in [-136, 109]), set by SetWindowToProfileGamut();
 * - or any user window SetWindow(min, max).
 *
 * A window of zero or negative width, a non-finite bound, or a component index beyond the pixel's
 * components throw at Update(), naming the parameter and its value.
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage = Image<float, TInputImage::ImageDimension>>
class ITK_TEMPLATE_EXPORT ComponentOpacityImageFilter
  : public ColorVolumeImageFilter<ImageToImageFilter<TInputImage, TOutputImage>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ComponentOpacityImageFilter);

  using Self = ComponentOpacityImageFilter;
  using Superclass = ColorVolumeImageFilter<ImageToImageFilter<TInputImage, TOutputImage>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(ComponentOpacityImageFilter, ImageToImageFilter);

  static constexpr unsigned int ImageDimension = TInputImage::ImageDimension;
  static constexpr unsigned int NumberOfComponents = PixelTraits<typename TInputImage::PixelType>::Dimension;
  using ComponentImageType = Image<float, ImageDimension>;
  using SelectFilterType = VectorIndexSelectionCastImageFilter<TInputImage, ComponentImageType>;
  using WindowFilterType = IntensityWindowingImageFilter<ComponentImageType, TOutputImage>;

  /** Which component (0 = L*, 1 = u*, 2 = v*). */
  itkSetMacro(Component, unsigned int);
  itkGetConstMacro(Component, unsigned int);
  itkSetMacro(WindowMinimum, double);
  itkGetConstMacro(WindowMinimum, double);
  itkSetMacro(WindowMaximum, double);
  itkGetConstMacro(WindowMaximum, double);

  void
  SetWindow(double minimum, double maximum)
  {
    this->SetWindowMinimum(minimum);
    this->SetWindowMaximum(maximum);
  }

  /** The documented fixed window of the current component: L* [0, 100]; u* and v* the profile's
   * gamut range. Call after SetComponent(). */
  void
  SetWindowToProfileGamut(const ColorProfile & profile = ColorProfile::SRGB())
  {
    if (m_Component == 0)
    {
      this->SetWindow(0.0, 100.0);
      return;
    }
    double u[2], v[2];
    profile.ComputeLuvGamutRange(u, v);
    if (m_Component == 1)
    {
      this->SetWindow(u[0], u[1]);
    }
    else
    {
      this->SetWindow(v[0], v[1]);
    }
  }

protected:
  ComponentOpacityImageFilter()
  {
    m_Select = SelectFilterType::New();
    m_Window = WindowFilterType::New();
    m_Window->SetInput(m_Select->GetOutput());
    m_Window->SetOutputMinimum(0);
    m_Window->SetOutputMaximum(1);
  }
  ~ComponentOpacityImageFilter() override = default;

  void
  VerifyPreconditions() ITKv5_CONST override
  {
    Superclass::VerifyPreconditions();
    if (m_Component >= NumberOfComponents)
    {
      itkExceptionMacro(<< "Component must be < " << NumberOfComponents << ", got " << m_Component);
    }
    if (!std::isfinite(m_WindowMinimum) || !std::isfinite(m_WindowMaximum))
    {
      itkExceptionMacro(<< "Window bounds must be finite, got WindowMinimum " << m_WindowMinimum << ", WindowMaximum "
                        << m_WindowMaximum);
    }
    if (!(m_WindowMaximum > m_WindowMinimum))
    {
      itkExceptionMacro(<< "Window has zero or negative width: WindowMinimum " << m_WindowMinimum << ", WindowMaximum "
                        << m_WindowMaximum);
    }
  }

  void
  GenerateData() override
  {
    auto progress = ProgressAccumulator::New();
    progress->SetMiniPipelineFilter(this);
    progress->RegisterInternalFilter(m_Select, 0.5f);
    progress->RegisterInternalFilter(m_Window, 0.5f);

    m_Select->SetInput(this->GetInput());
    m_Select->SetIndex(m_Component);
    m_Select->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
    m_Window->SetWindowMinimum(static_cast<float>(m_WindowMinimum));
    m_Window->SetWindowMaximum(static_cast<float>(m_WindowMaximum));
    m_Window->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
    // The window filter writes into this filter's output: it must run even when its own inputs
    // and parameters did not change (this filter may run for a reason it does not see).
    m_Window->GraftOutput(this->GetOutput());
    m_Window->Modified();
    ColorVolumeDetail::ResetMiniPipelineOnFailure(m_Window, [this] { m_Window->Update(); });
    this->GraftOutput(m_Window->GetOutput());
    // The internal filters' last progress reports may come from worker threads that observers
    // never see: report the end from here.
    this->UpdateProgress(1.0f);
  }

  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "Component: " << m_Component << std::endl;
    os << indent << "WindowMinimum: " << m_WindowMinimum << std::endl;
    os << indent << "WindowMaximum: " << m_WindowMaximum << std::endl;
  }

private:
  unsigned int m_Component{ 0 };
  double m_WindowMinimum{ 0.0 };
  double m_WindowMaximum{ 100.0 };
  typename SelectFilterType::Pointer m_Select;
  typename WindowFilterType::Pointer m_Window;
};
} // end namespace itk

#endif
