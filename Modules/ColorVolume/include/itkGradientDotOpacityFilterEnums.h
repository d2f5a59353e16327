/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkGradientDotOpacityFilterEnums_h
#define itkGradientDotOpacityFilterEnums_h

#include <cstdint>
#include <ostream>

namespace itk
{
/** \class GradientDotOpacityFilterEnums
 * \brief Enums for GradientDotOpacityFilter.
 * \ingroup ColorVolume
 */
class GradientDotOpacityFilterEnums
{
public:
  /** \brief Which of the paper's gradient dot product transfer functions (section 6.3). */
  enum class Mode : uint8_t
  {
    /** eq. 16: max_i (1 - G.G_i), the largest angular change, whatever the magnitude. */
    AngularDifference,
    /** eq. 17: max_i (1 - G.G_i) |g|, the largest angular change weighted by magnitude. */
    WeightedAngularDifference,
    /** eq. 18: max_i (G.G_i) |g|, magnitude where the gradient continues (oriented structure). */
    WeightedAlignment
  };
};

inline std::ostream &
operator<<(std::ostream & out, const GradientDotOpacityFilterEnums::Mode value)
{
  switch (value)
  {
    case GradientDotOpacityFilterEnums::Mode::AngularDifference:
      return out << "itk::GradientDotOpacityFilterEnums::Mode::AngularDifference";
    case GradientDotOpacityFilterEnums::Mode::WeightedAngularDifference:
      return out << "itk::GradientDotOpacityFilterEnums::Mode::WeightedAngularDifference";
    case GradientDotOpacityFilterEnums::Mode::WeightedAlignment:
      return out << "itk::GradientDotOpacityFilterEnums::Mode::WeightedAlignment";
  }
  return out << "INVALID VALUE FOR itk::GradientDotOpacityFilterEnums::Mode";
}
} // end namespace itk

#endif
