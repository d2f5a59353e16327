/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkStraightAlphaImageFilter_h
#define itkStraightAlphaImageFilter_h

#include "itkUnaryFunctorImageFilter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace itk
{
namespace Functor
{
/** \class StraightAlpha
 * \brief Premultiplied (associated) RGBA to straight (unassociated) RGBA: color C / A, alpha A.
 *
 * Integer components mean [0, max] as [0, 1] (an 8-bit 255 is 1); the result is rounded to the
 * nearest code and clamped to the output's range, float output is kept unclamped. A pixel of
 * alpha 0 (or of a non-finite component) has no color: it becomes 0. The inverse is exact only
 * from float input: 8-bit premultiplied color has lost up to 0.5 / A codes of the straight color,
 * so convert the caster's float output when the straight color must be exact.
 *
 * \ingroup ColorVolumeIO
 */
template <typename TInput, typename TOutput>
class StraightAlpha
{
public:
  using InputComponent = typename TInput::ValueType;
  using OutputComponent = typename TOutput::ValueType;

  bool
  operator==(const StraightAlpha &) const
  {
    return true;
  }
  bool
  operator!=(const StraightAlpha &) const
  {
    return false;
  }

  TOutput
  operator()(const TInput & in) const
  {
    const double unitIn =
      std::is_integral<InputComponent>::value ? double(std::numeric_limits<InputComponent>::max()) : 1.0;
    double v[4];
    for (unsigned int c = 0; c < 4; ++c)
    {
      v[c] = double(in[c]) / unitIn;
    }
    const bool finite = std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) && std::isfinite(v[3]);
    const double a = finite ? v[3] : 0.0;
    TOutput out;
    for (unsigned int c = 0; c < 4; ++c)
    {
      const double straight = c == 3 ? a : (a > 0.0 ? v[c] / a : 0.0);
      if constexpr (std::is_integral<OutputComponent>::value)
      {
        const double top = double(std::numeric_limits<OutputComponent>::max());
        out[c] = static_cast<OutputComponent>(std::lround(std::min(std::max(straight, 0.0), 1.0) * top));
      }
      else
      {
        out[c] = static_cast<OutputComponent>(straight);
      }
    }
    return out;
  }
};
} // namespace Functor

/** \class StraightAlphaImageFilter
 * \brief Turns an RGBA image of premultiplied color (ColorVolumeRayCastImageFilter's output) into
 * straight color, the convention of PNG and of TIFF whose ExtraSamples tag says unassociated alpha
 * (Functor::StraightAlpha; from float input to 8 bits the color is the nearest code to C / A).
 *
 * \ingroup ColorVolumeIO
 */
template <typename TInputImage, typename TOutputImage = TInputImage>
class StraightAlphaImageFilter
  : public UnaryFunctorImageFilter<
      TInputImage,
      TOutputImage,
      Functor::StraightAlpha<typename TInputImage::PixelType, typename TOutputImage::PixelType>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(StraightAlphaImageFilter);

  using Self = StraightAlphaImageFilter;
  using Superclass =
    UnaryFunctorImageFilter<TInputImage,
                            TOutputImage,
                            Functor::StraightAlpha<typename TInputImage::PixelType, typename TOutputImage::PixelType>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(StraightAlphaImageFilter, UnaryFunctorImageFilter);

protected:
  StraightAlphaImageFilter() = default;
  ~StraightAlphaImageFilter() override = default;
};
} // end namespace itk

#endif
