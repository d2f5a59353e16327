/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeRayCastImageFilterEnums_h
#define itkColorVolumeRayCastImageFilterEnums_h

#include <cstdint>
#include <ostream>

namespace itk
{
/** \class ColorVolumeRayCastImageFilterEnums
 * \brief Enums for ColorVolumeRayCastImageFilter.
 * \ingroup VolumeRender
 */
class ColorVolumeRayCastImageFilterEnums
{
public:
  /** Projection of the camera. */
  enum class Projection : uint8_t
  {
    Orthographic,
    Perspective
  };
  /** The six anatomical views, in ITK's LPS physical space: the camera looks at the patient from
   * the named side (Anterior: from the front, looking toward posterior; Superior: from above). */
  enum class View : uint8_t
  {
    Anterior,
    Posterior,
    Left,
    Right,
    Superior,
    Inferior
  };
  /** Where the parts of ObliqueSubSampling are also cut at the faces of cells (the filter's
   * CellFacePieces): never, always, or (the default) when a perspective camera's eye lies inside
   * the rendered box, the view whose error the cut removes (docs/performance.md). */
  enum class CellFacePieces : uint8_t
  {
    Off,
    On,
    EyeInside
  };
};

inline std::ostream &
operator<<(std::ostream & out, const ColorVolumeRayCastImageFilterEnums::Projection value)
{
  return out << (value == ColorVolumeRayCastImageFilterEnums::Projection::Orthographic
                   ? "itk::ColorVolumeRayCastImageFilterEnums::Projection::Orthographic"
                   : "itk::ColorVolumeRayCastImageFilterEnums::Projection::Perspective");
}

inline std::ostream &
operator<<(std::ostream & out, const ColorVolumeRayCastImageFilterEnums::View value)
{
  const char * names[] = { "Anterior", "Posterior", "Left", "Right", "Superior", "Inferior" };
  const auto i = static_cast<unsigned int>(value);
  return out << "itk::ColorVolumeRayCastImageFilterEnums::View::" << (i < 6 ? names[i] : "INVALID");
}

inline std::ostream &
operator<<(std::ostream & out, const ColorVolumeRayCastImageFilterEnums::CellFacePieces value)
{
  const char * names[] = { "Off", "On", "EyeInside" };
  const auto i = static_cast<unsigned int>(value);
  return out << "itk::ColorVolumeRayCastImageFilterEnums::CellFacePieces::" << (i < 3 ? names[i] : "INVALID");
}
} // end namespace itk

#endif
