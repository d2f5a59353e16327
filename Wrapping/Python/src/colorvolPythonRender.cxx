/*=========================================================================
 *
 *  colorvol's Python bindings: the ray caster (ColorVolumeRayCastImageFilter), its camera,
 *  cut-aways and bricking set from colorvol render's option values.
 *
 *=========================================================================*/
#include "colorvolPythonArrays.h"
#include "colorvolPythonModule.h"
#include "colorvolPythonRun.h"

#include "colorvolRenderOptions.h"

#include <pybind11/stl.h>

#include <map>

namespace colorvol
{
namespace python
{
namespace
{
/** What render takes besides the tool's options: the background (R, G, B, A) and, when given,
 * the caster's settings by name. */
struct Extras
{
  std::array<double, 4> background;
  std::map<std::string, double> settings;
};

template <typename TCaster, typename TComponent>
py::array
Render(const py::array & rgb,
       const py::array & opacity,
       const Geometry & g,
       const Arguments & a,
       const Extras & e,
       const py::object & progress)
{
  using ColorImage = typename TCaster::ColorImageType;
  const auto color = Contiguous<TComponent>(rgb);
  const auto alpha = Contiguous<float>(opacity);
  const auto zyx = VolumeShape(color, 3, "render's rgb");
  if (VolumeShape(alpha, 0, "render's opacity") != zyx)
  {
    throw ArgumentError("render's opacity has shape (" + std::to_string(alpha.shape(0)) + ", " +
                        std::to_string(alpha.shape(1)) + ", " + std::to_string(alpha.shape(2)) +
                        "), not the rgb's (z, y, x) (" + std::to_string(zyx[0]) + ", " + std::to_string(zyx[1]) + ", " +
                        std::to_string(zyx[2]) + ")");
  }
  auto caster = TCaster::New();
  SetBricking(a, caster.GetPointer());
  caster->SetColorImage(ImageOver<ColorImage>(color, zyx, g));
  caster->SetOpacityImage(ImageOver<FloatImage>(alpha, zyx, g));
  SetCamera(a, caster.GetPointer());
  SetCutAways(a, caster.GetPointer());
  itk::FixedArray<double, 4> background;
  for (unsigned int c = 0; c < 4; ++c)
  {
    background[c] = e.background[c];
  }
  caster->SetBackground(background);
  const std::map<std::string, void (TCaster::*)(double)> setters = {
    { "early_termination", &TCaster::SetEarlyRayTerminationThreshold },
    { "specular", &TCaster::SetSpecularCoefficient },
    { "specular_power", &TCaster::SetSpecularPower },
    { "view_angle", &TCaster::SetViewAngle },
    { "camera_distance", &TCaster::SetCameraDistance },
    { "opacity_unit_distance", &TCaster::SetOpacityUnitDistance },
  };
  for (const auto & s : e.settings)
  {
    const auto it = setters.find(s.first);
    if (it == setters.end())
    {
      throw ArgumentError("render has no setting '" + s.first + "'");
    }
    (caster.GetPointer()->*(it->second))(s.second);
  }
  Run(caster, progress);
  typename TCaster::OutputImageType::Pointer out = caster->GetOutput();
  out->DisconnectPipeline();
  return ArrayOf<float>(out.GetPointer(), 4);
}
} // namespace

void
AddRender(py::module_ & m)
{
  m.def(
    "render",
    [](const py::array & rgb,
       const py::array & opacity,
       const py::object & spacing,
       const py::object & origin,
       const py::object & direction,
       const std::map<std::string, std::vector<std::string>> & options,
       const std::array<double, 4> & background,
       const std::map<std::string, double> & settings,
       const py::object & progress) {
      const auto g = ReadGeometry(spacing, origin, direction);
      Arguments a;
      a.values = options;
      const Extras e{ background, settings };
      if (ComponentOf(opacity, "render's opacity") != Component::Float32)
      {
        throw ArgumentError("render's opacity has dtype " + DtypeName(opacity) + "; expected float32", true);
      }
      switch (ComponentOf(rgb, "render's rgb"))
      {
        case Component::UInt8:
          return Render<RenderCaster, uint8_t>(rgb, opacity, g, a, e, progress);
        case Component::Float32:
          return Render<FloatColorRenderCaster, float>(rgb, opacity, g, a, e, progress);
        default:
          throw ArgumentError("render's rgb has dtype " + DtypeName(rgb) + "; expected uint8 or float32", true);
      }
    },
    py::arg("rgb"),
    py::arg("opacity"),
    py::arg("spacing"),
    py::arg("origin"),
    py::arg("direction"),
    py::arg("options"),
    py::arg("background"),
    py::arg("settings"),
    py::arg("progress"));
}
} // namespace python
} // namespace colorvol
