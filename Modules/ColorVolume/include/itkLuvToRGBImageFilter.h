/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkLuvToRGBImageFilter_h
#define itkLuvToRGBImageFilter_h

#include "itkUnaryFunctorImageFilter.h"
#include "itkColorProfile.h"
#include "itkColorVolumeFastMath.h"
#include "itkColorVolumeImageFilter.h"
#include "itkPixelTraits.h"

#include <type_traits>

namespace itk
{
namespace Functor
{
/** \class LuvToRGB
 * \brief Converts CIE L*u*v* back to encoded RGB, the inverse of Functor::RGBToLuv.
 *
 *   Y = Yn ((L* + 16)/116)^3 if L* > 8, else Yn L* / kappa
 *   u' = u* / (13 L*) + u'n, v' = v* / (13 L*) + v'n
 *   X = Y 9u'/(4v'),  Z = Y (12 - 3u' - 20v')/(4v'),  RGB = M^-1 XYZ, then the transfer curve.
 *
 * Computed in double. L* = 0 gives black, v' = 0 (no finite XYZ) gives X = Z = 0.
 * Integer output is rounded to nearest after clamping to [0, 1] (so 8-bit -> Luv(float) -> 8-bit
 * returns every code); float output is not clamped; NaN components of the result become 0.
 * \ingroup ColorVolume
 */
template <typename TInput, typename TOutput>
class LuvToRGB
{
public:
  using InputComponentType = typename PixelTraits<TInput>::ValueType;
  using OutputComponentType = typename PixelTraits<TOutput>::ValueType;
  static_assert(PixelTraits<TInput>::Dimension == 3, "LuvToRGB needs a 3-component input pixel");
  static_assert(PixelTraits<TOutput>::Dimension == 3, "LuvToRGB needs a 3-component output pixel");
  static constexpr bool OutputIsInteger = std::is_integral<OutputComponentType>::value;

  LuvToRGB() { this->SetProfile(ColorProfile::SRGB()); }

  void
  SetProfile(const ColorProfile & profile)
  {
    m_Profile = profile;
    m_Inverse = profile.GetXYZToRGBMatrix();
    m_Un = profile.GetWhiteUPrime();
    m_Vn = profile.GetWhiteVPrime();
    m_Yn = profile.GetWhiteXYZ()[1];
  }
  const ColorProfile &
  GetProfile() const
  {
    return m_Profile;
  }

  bool
  operator==(const LuvToRGB & other) const
  {
    return m_Profile == other.m_Profile;
  }
  bool
  operator!=(const LuvToRGB & other) const
  {
    return !(*this == other);
  }

  inline TOutput
  operator()(const TInput & in) const
  {
    const double L = static_cast<double>(in[0]);
    const double u = static_cast<double>(in[1]);
    const double v = static_cast<double>(in[2]);
    double xyz[3] = { 0.0, 0.0, 0.0 };
    if (L != 0.0 && std::isfinite(L))
    {
      const double f = (L + 16.0) / 116.0;
      const double Y = m_Yn * (L > 8.0 ? f * f * f : L / ColorVolumeMath::CIEKappa);
      const double up = u / (13.0 * L) + m_Un;
      const double vp = v / (13.0 * L) + m_Vn;
      xyz[1] = Y;
      if (vp != 0.0)
      {
        xyz[0] = Y * 9.0 * up / (4.0 * vp);
        xyz[2] = Y * (12.0 - 3.0 * up - 20.0 * vp) / (4.0 * vp);
      }
    }
    TOutput out;
    for (unsigned int c = 0; c < 3; ++c)
    {
      const double lin = m_Inverse(c, 0) * xyz[0] + m_Inverse(c, 1) * xyz[1] + m_Inverse(c, 2) * xyz[2];
      double e = m_Profile.FromLinear(lin);
      e = std::isfinite(e) ? e : 0.0;
      if constexpr (OutputIsInteger)
      {
        constexpr double maxValue = static_cast<double>(std::numeric_limits<OutputComponentType>::max());
        e = std::min(std::max(e, 0.0), 1.0);
        out[c] = static_cast<OutputComponentType>(std::lround(e * maxValue));
      }
      else
      {
        out[c] = static_cast<OutputComponentType>(e);
      }
    }
    return out;
  }

private:
  ColorProfile m_Profile;
  ColorProfile::MatrixType m_Inverse;
  double m_Un{ 0 };
  double m_Vn{ 0 };
  double m_Yn{ 1 };
};
} // end namespace Functor

/** \class LuvToRGBImageFilter
 * \brief Converts CIE L*u*v* (Vector<float|double, 3>) back to encoded RGB, the inverse of
 * RGBToLuvImageFilter for the same ColorProfile.
 *
 * Output pixels RGBPixel<T> or Vector<T, 3> for T in {unsigned char, unsigned short, float,
 * double}. See Functor::LuvToRGB for the formulas and the numerical policy.
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage>
class ITK_TEMPLATE_EXPORT LuvToRGBImageFilter
  : public ColorVolumeImageFilter<
      UnaryFunctorImageFilter<TInputImage,
                              TOutputImage,
                              Functor::LuvToRGB<typename TInputImage::PixelType, typename TOutputImage::PixelType>>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(LuvToRGBImageFilter);

  using Self = LuvToRGBImageFilter;
  using FunctorType = Functor::LuvToRGB<typename TInputImage::PixelType, typename TOutputImage::PixelType>;
  using Superclass = ColorVolumeImageFilter<UnaryFunctorImageFilter<TInputImage, TOutputImage, FunctorType>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(LuvToRGBImageFilter, UnaryFunctorImageFilter);

  static constexpr unsigned int ImageDimension = TOutputImage::ImageDimension;

  void
  SetProfile(const ColorProfile & profile)
  {
    if (this->GetFunctor().GetProfile() != profile)
    {
      this->GetFunctor().SetProfile(profile);
      this->Modified();
    }
  }
  const ColorProfile &
  GetProfile() const
  {
    return this->GetFunctor().GetProfile();
  }

protected:
  LuvToRGBImageFilter() = default;
  ~LuvToRGBImageFilter() override = default;

  void
  VerifyPreconditions() ITKv5_CONST override
  {
    Superclass::VerifyPreconditions();
    std::string why;
    if (!this->GetProfile().IsValid(&why))
    {
      itkExceptionMacro(<< "Profile \"" << this->GetProfile().GetName() << "\" is invalid: " << why);
    }
  }

  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "Profile: " << this->GetProfile() << std::endl;
  }
};
} // end namespace itk

#endif
