/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicTransferFunction_h
#define itkPhotographicTransferFunction_h

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace itk
{
/** \class PhotographicTransferFunctionEnums
 * \brief The opacity transfer functions of Ebert et al. 2002 for photographic volumes.
 * \ingroup ColorVolume
 */
class PhotographicTransferFunctionEnums
{
public:
  /** The feature an opacity is derived from (before eq. 13). */
  enum class TransferFunction : uint8_t
  {
    L,           ///< L* through its fixed window [0, 100] (section 6.1, Fig. 2b)
    U,           ///< u* through the profile's gamut window (Fig. 2c)
    V,           ///< v* through the profile's gamut window (Fig. 2d)
    RGBGradient, ///< RGB color distance gradient magnitude (eq. 14, Fig. 6a)
    LuvGradient, ///< L*u*v* color distance gradient magnitude (eq. 15, Fig. 6b)
    RGBDot16,    ///< eq. 16 on the RGB gradient
    RGBDot17,    ///< eq. 17 on the RGB gradient
    RGBDot18,    ///< eq. 18 on the RGB gradient (Fig. 8a)
    LuvDot16,    ///< eq. 16 on the L*u*v* gradient
    LuvDot17,    ///< eq. 17 on the L*u*v* gradient
    LuvDot18     ///< eq. 18 on the L*u*v* gradient (Fig. 8b)
  };
};

/** The transfer functions by name, as the command-line tool spells them ("L", "u", "v",
 * "rgb-grad", "luv-grad", "rgb-dot16" ... "luv-dot18"), and what each needs.
 * \ingroup ColorVolume */
namespace PhotographicTransferFunction
{
using TransferFunctionEnum = PhotographicTransferFunctionEnums::TransferFunction;

/** Every transfer function, in the order of the enum. */
inline const std::vector<TransferFunctionEnum> &
All()
{
  static const std::vector<TransferFunctionEnum> all = {
    TransferFunctionEnum::L,           TransferFunctionEnum::U,           TransferFunctionEnum::V,
    TransferFunctionEnum::RGBGradient, TransferFunctionEnum::LuvGradient, TransferFunctionEnum::RGBDot16,
    TransferFunctionEnum::RGBDot17,    TransferFunctionEnum::RGBDot18,    TransferFunctionEnum::LuvDot16,
    TransferFunctionEnum::LuvDot17,    TransferFunctionEnum::LuvDot18
  };
  return all;
}

inline const char *
Name(TransferFunctionEnum tf)
{
  static const char * const names[] = { "L",         "u",         "v",         "rgb-grad",  "luv-grad", "rgb-dot16",
                                        "rgb-dot17", "rgb-dot18", "luv-dot16", "luv-dot17", "luv-dot18" };
  const auto i = static_cast<unsigned int>(tf);
  return i < 11 ? names[i] : "INVALID";
}

/** Every name, in the order of All(). */
inline const std::vector<std::string> &
Names()
{
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const TransferFunctionEnum tf : All())
    {
      n.emplace_back(Name(tf));
    }
    return n;
  }();
  return names;
}

/** The transfer function called \a name; false when there is none. */
inline bool
FromName(const std::string & name, TransferFunctionEnum & tf)
{
  for (const TransferFunctionEnum candidate : All())
  {
    if (name == Name(candidate))
    {
      tf = candidate;
      return true;
    }
  }
  return false;
}

/** Whether the feature is a color distance gradient's (magnitude or dot products). */
inline bool
UsesGradient(TransferFunctionEnum tf)
{
  return tf != TransferFunctionEnum::L && tf != TransferFunctionEnum::U && tf != TransferFunctionEnum::V;
}

/** Whether the gradient is taken of the RGB input itself (else of its L*u*v*). */
inline bool
UsesRGBGradient(TransferFunctionEnum tf)
{
  return tf == TransferFunctionEnum::RGBGradient || tf == TransferFunctionEnum::RGBDot16 ||
         tf == TransferFunctionEnum::RGBDot17 || tf == TransferFunctionEnum::RGBDot18;
}

/** Whether the feature is a gradient dot product (eq. 16-18). */
inline bool
UsesDotProducts(TransferFunctionEnum tf)
{
  return UsesGradient(tf) && tf != TransferFunctionEnum::RGBGradient && tf != TransferFunctionEnum::LuvGradient;
}

/** The paper's equation of a dot product function: 16, 17 or 18 (0 for the others). */
inline unsigned int
DotEquation(TransferFunctionEnum tf)
{
  switch (tf)
  {
    case TransferFunctionEnum::RGBDot16:
    case TransferFunctionEnum::LuvDot16:
      return 16;
    case TransferFunctionEnum::RGBDot17:
    case TransferFunctionEnum::LuvDot17:
      return 17;
    case TransferFunctionEnum::RGBDot18:
    case TransferFunctionEnum::LuvDot18:
      return 18;
    default:
      return 0;
  }
}

/** How far the feature at a voxel reads the input: 0 (components), 1 (gradient magnitudes) or
 * 2 (dot products of neighbouring gradients). */
inline unsigned int
StencilRadius(TransferFunctionEnum tf)
{
  return UsesDotProducts(tf) ? 2u : (UsesGradient(tf) ? 1u : 0u);
}

/** The eq. 13 scale that maps the feature's typical range to [0, 1]: 1 for the components and
 * eq. 16 (already in [0, 1] and [0, 2]), 1/40 for the L*u*v* gradient functions (dE*uv of tissue
 * reaches about 40), 1/120 for the 8-bit RGB ones. */
inline double
DefaultScale(TransferFunctionEnum tf)
{
  if (!UsesGradient(tf) || DotEquation(tf) == 16)
  {
    return 1.0;
  }
  return UsesRGBGradient(tf) ? 1.0 / 120.0 : 1.0 / 40.0;
}
/** The paper's figure of the function's slice image ("Fig. 2b" ... "Fig. 8b"). */
inline const char *
Figure(TransferFunctionEnum tf)
{
  static const char * const figures[] = { "Fig. 2b",         "Fig. 2c",         "Fig. 2d",         "Fig. 6a",
                                          "Fig. 6b",         "Fig. 8 (eq. 16)", "Fig. 8 (eq. 17)", "Fig. 8a",
                                          "Fig. 8 (eq. 16)", "Fig. 8 (eq. 17)", "Fig. 8b" };
  const auto i = static_cast<unsigned int>(tf);
  return i < 11 ? figures[i] : "INVALID";
}

/** A name for files of the feature: "L", "u", "v", "rgb_gradient_magnitude",
 * "luv_gradient_magnitude", "rgb_dot_eq16" ... "luv_dot_eq18". */
inline std::string
FeatureName(TransferFunctionEnum tf)
{
  if (!UsesGradient(tf))
  {
    return Name(tf);
  }
  const std::string space = UsesRGBGradient(tf) ? "rgb" : "luv";
  return UsesDotProducts(tf) ? space + "_dot_eq" + std::to_string(DotEquation(tf)) : space + "_gradient_magnitude";
}

/** The fixed display window [0, DisplayWindow] of the feature, for 8- and 16-bit images of it: 1
 * for the components (already in [0, 1]), 2 for eq. 16 (in [0, 2]), 256 for the other RGB
 * gradient functions (8-bit RGB distances; larger ones saturate), 128 for the other L*u*v* ones
 * (dE*uv). Never the data's own range, so that images of different volumes compare. */
inline double
DisplayWindow(TransferFunctionEnum tf)
{
  if (!UsesGradient(tf))
  {
    return 1.0;
  }
  if (DotEquation(tf) == 16)
  {
    return 2.0;
  }
  return UsesRGBGradient(tf) ? 256.0 : 128.0;
}
} // namespace PhotographicTransferFunction

inline std::ostream &
operator<<(std::ostream & out, const PhotographicTransferFunctionEnums::TransferFunction value)
{
  return out << "itk::PhotographicTransferFunctionEnums::TransferFunction::"
             << PhotographicTransferFunction::Name(value);
}
} // end namespace itk

#endif
