/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkOpacityTransferImageFilter_h
#define itkOpacityTransferImageFilter_h

#include "itkColorVolumeImageFilter.h"
#include "itkUnaryFunctorImageFilter.h"

#include <cmath>

namespace itk
{
namespace Functor
{
/** \class OpacityTransfer
 * \brief rendered opacity = clamp((alpha * scale)^exponent, 0, 1) (Ebert et al. 2002, eq. 13).
 *
 * A non-positive alpha * scale gives 0 (pow is never called on a negative base); a value >= 1
 * gives 1 without calling pow; NaN input gives 0 (transparent), +Inf gives 1.
 * \ingroup ColorVolume
 */
template <typename TInput, typename TOutput>
class OpacityTransfer
{
public:
  bool
  operator==(const OpacityTransfer & other) const
  {
    return m_Scale == other.m_Scale && m_Exponent == other.m_Exponent;
  }
  bool
  operator!=(const OpacityTransfer & other) const
  {
    return !(*this == other);
  }

  void
  SetScale(double s)
  {
    m_Scale = s;
  }
  double
  GetScale() const
  {
    return m_Scale;
  }
  void
  SetExponent(double e)
  {
    m_Exponent = e;
  }
  double
  GetExponent() const
  {
    return m_Exponent;
  }

  inline TOutput
  operator()(const TInput & alpha) const
  {
    const double a = static_cast<double>(alpha) * m_Scale;
    if (!(a > 0.0)) // also NaN
    {
      return TOutput(0);
    }
    if (a >= 1.0)
    {
      return TOutput(1);
    }
    const double r = m_Exponent == 1.0 ? a : std::pow(a, m_Exponent);
    return static_cast<TOutput>(r < 1.0 ? r : 1.0);
  }

private:
  double m_Scale{ 1.0 };
  double m_Exponent{ 1.0 };
};
} // end namespace Functor

/** \class OpacityTransferImageFilter
 * \brief The paper's final opacity transfer, eq. 13: clamp((alpha * Scale)^Exponent, 0, 1).
 *
 * Scale (default 1, finite, >= 0) controls the overall opaqueness, Exponent (default 1, finite,
 * > 0) the sharpness of the fall-off (larger = sharper). Invalid values are accepted by the
 * setters and rejected at Update() with an exception naming the parameter and its value.
 * Output in [0, 1], never NaN (see Functor::OpacityTransfer).
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage = TInputImage>
class ITK_TEMPLATE_EXPORT OpacityTransferImageFilter
  : public ColorVolumeImageFilter<UnaryFunctorImageFilter<
      TInputImage,
      TOutputImage,
      Functor::OpacityTransfer<typename TInputImage::PixelType, typename TOutputImage::PixelType>>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(OpacityTransferImageFilter);

  using Self = OpacityTransferImageFilter;
  using FunctorType = Functor::OpacityTransfer<typename TInputImage::PixelType, typename TOutputImage::PixelType>;
  using Superclass = ColorVolumeImageFilter<UnaryFunctorImageFilter<TInputImage, TOutputImage, FunctorType>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(OpacityTransferImageFilter, UnaryFunctorImageFilter);

  void
  SetScale(double scale)
  {
    if (scale != this->GetFunctor().GetScale())
    {
      this->GetFunctor().SetScale(scale);
      this->Modified();
    }
  }
  double
  GetScale() const
  {
    return this->GetFunctor().GetScale();
  }
  void
  SetExponent(double exponent)
  {
    if (exponent != this->GetFunctor().GetExponent())
    {
      this->GetFunctor().SetExponent(exponent);
      this->Modified();
    }
  }
  double
  GetExponent() const
  {
    return this->GetFunctor().GetExponent();
  }

protected:
  OpacityTransferImageFilter() = default;
  ~OpacityTransferImageFilter() override = default;

  void
  VerifyPreconditions() ITKv5_CONST override
  {
    Superclass::VerifyPreconditions();
    const double scale = this->GetScale();
    const double exponent = this->GetExponent();
    if (!(std::isfinite(scale) && scale >= 0.0))
    {
      itkExceptionMacro(<< "Scale must be finite and >= 0, got " << scale);
    }
    if (!(std::isfinite(exponent) && exponent > 0.0))
    {
      itkExceptionMacro(<< "Exponent must be finite and > 0, got " << exponent);
    }
  }

  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "Scale: " << this->GetScale() << std::endl;
    os << indent << "Exponent: " << this->GetExponent() << std::endl;
  }
};
} // end namespace itk

#endif
