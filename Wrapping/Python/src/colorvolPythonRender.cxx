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

#include "itkHeldRegionImageSource.h"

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

template <typename TCaster>
void
Configure(TCaster * caster, const Arguments & a, const Extras & e);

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
  caster->SetColorImage(ImageOver<ColorImage>(color, zyx, g));
  caster->SetOpacityImage(ImageOver<FloatImage>(alpha, zyx, g));
  Configure(caster.GetPointer(), a, e);
  Run(caster, progress);
  typename TCaster::OutputImageType::Pointer out = caster->GetOutput();
  out->DisconnectPipeline();
  return ArrayOf<float>(out.GetPointer(), 4);
}

/** The tool's options and the extras onto \a caster. */
template <typename TCaster>
void
Configure(TCaster * caster, const Arguments & a, const Extras & e)
{
  SetBricking(a, caster);
  SetCamera(a, caster);
  SetCutAways(a, caster);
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
    (caster->*(it->second))(s.second);
  }
}

/** A region (x0, y0, z0, x1, y1, z1: first and one past the last index) as an ITK region. */
itk::ImageRegion<3>
RegionOf(const std::array<long, 6> & box)
{
  itk::ImageRegion<3> region;
  for (unsigned int k = 0; k < 3; ++k)
  {
    if (box[k + 3] <= box[k])
    {
      throw ArgumentError("region expects (x0, y0, z0, x1, y1, z1) with x0 < x1, y0 < y1, z0 < z1");
    }
    region.SetIndex(k, box[k]);
    region.SetSize(k, itk::SizeValueType(box[k + 3] - box[k]));
  }
  return region;
}

std::array<long, 6>
BoxOf(const itk::ImageRegion<3> & region)
{
  std::array<long, 6> box;
  for (unsigned int k = 0; k < 3; ++k)
  {
    box[k] = long(region.GetIndex(k));
    box[k + 3] = long(region.GetIndex(k) + itk::IndexValueType(region.GetSize(k)));
  }
  return box;
}

/** A source of the whole volume \a whole (x, y, z sizes) holding \a array, whose first voxel is
 * \a start (x, y, z). */
template <typename TImage, typename TComponent>
typename itk::HeldRegionImageSource<TImage>::Pointer
HeldSource(const py::array_t<TComponent, py::array::c_style> & array,
           unsigned int channels,
           const std::array<long, 3> & start,
           const std::array<long, 3> & whole,
           const Geometry & g,
           const std::string & what)
{
  const auto zyx = VolumeShape(array, channels, what);
  auto source = itk::HeldRegionImageSource<TImage>::New();
  source->SetImage(ImageOver<TImage>(array, zyx, g, { { start[0], start[1], start[2] } }));
  typename TImage::RegionType largest;
  for (unsigned int k = 0; k < 3; ++k)
  {
    largest.SetSize(k, itk::SizeValueType(whole[k]));
  }
  source->SetLargestRegion(largest);
  return source;
}

/** The 8-bit caster of a part of the whole volume (over held-region sources), the tool's options
 * and the settings on it, its background 0 (parts composite over it later). */
RenderCaster::Pointer
HeldCaster(const RGBImage * color,
           const FloatImage * opacity,
           const std::map<std::string, std::vector<std::string>> & options,
           const std::map<std::string, double> & settings)
{
  Arguments a;
  a.values = options;
  auto caster = RenderCaster::New();
  caster->SetColorImage(color);
  caster->SetOpacityImage(opacity);
  Configure(caster.GetPointer(), a, Extras{ { { 0, 0, 0, 0 } }, settings });
  return caster;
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
  m.def(
    "render_plan",
    [](const std::array<long, 3> & whole,
       const py::object & spacing,
       const py::object & origin,
       const py::object & direction,
       const std::map<std::string, std::vector<std::string>> & options,
       const std::map<std::string, double> & settings) {
      // The camera of the whole volume, with one voxel held: the bricks front to back.
      const auto g = ReadGeometry(spacing, origin, direction);
      const py::array_t<uint8_t, py::array::c_style> voxel({ 1, 1, 1, 3 });
      const py::array_t<float, py::array::c_style> alpha({ 1, 1, 1 });
      const auto color = HeldSource<RGBImage, uint8_t>(voxel, 3, { { 0, 0, 0 } }, whole, g, "render_plan");
      const auto opacity = HeldSource<FloatImage, float>(alpha, 0, { { 0, 0, 0 } }, whole, g, "render_plan");
      const auto caster = HeldCaster(color->GetOutput(), opacity->GetOutput(), options, settings);
      caster->UpdateOutputInformation();
      std::vector<std::array<long, 6>> boxes;
      for (const auto & region : caster->GetBrickRegionsFrontToBack())
      {
        boxes.push_back(BoxOf(region));
      }
      return boxes;
    },
    py::arg("whole"),
    py::arg("spacing"),
    py::arg("origin"),
    py::arg("direction"),
    py::arg("options"),
    py::arg("settings"));
  m.def(
    "render_part",
    [](const py::array & rgb,
       const py::array & opacity,
       const std::array<long, 3> & colorStart,
       const std::array<long, 3> & opacityStart,
       const std::array<long, 3> & whole,
       const std::array<long, 6> & part,
       const py::object & spacing,
       const py::object & origin,
       const py::object & direction,
       const std::map<std::string, std::vector<std::string>> & options,
       const std::map<std::string, double> & settings) {
      const auto g = ReadGeometry(spacing, origin, direction);
      if (ComponentOf(rgb, "render_part's rgb") != Component::UInt8 ||
          ComponentOf(opacity, "render_part's opacity") != Component::Float32)
      {
        throw ArgumentError("render_part takes uint8 RGB and float32 opacity", true);
      }
      const auto c = Contiguous<uint8_t>(rgb);
      const auto o = Contiguous<float>(opacity);
      const auto color = HeldSource<RGBImage, uint8_t>(c, 3, colorStart, whole, g, "render_part's rgb");
      const auto alpha = HeldSource<FloatImage, float>(o, 0, opacityStart, whole, g, "render_part's opacity");
      const auto caster = HeldCaster(color->GetOutput(), alpha->GetOutput(), options, settings);
      caster->SetPartialRegion(RegionOf(part));
      // Only the pixels whose rays may meet the part: (image, row, column of its first pixel).
      caster->UpdateOutputInformation();
      const auto footprint = caster->GetPartialRegionFootprint();
      if (footprint.GetNumberOfPixels() == 0)
      {
        return py::object(py::none());
      }
      caster->GetOutput()->SetRequestedRegion(footprint);
      Run(caster, py::none());
      RenderCaster::OutputImageType::Pointer out = caster->GetOutput();
      out->DisconnectPipeline();
      return py::object(
        py::make_tuple(ArrayOf<float>(out.GetPointer(), 4), footprint.GetIndex(1), footprint.GetIndex(0)));
    },
    py::arg("rgb"),
    py::arg("opacity"),
    py::arg("color_start"),
    py::arg("opacity_start"),
    py::arg("whole"),
    py::arg("part"),
    py::arg("spacing"),
    py::arg("origin"),
    py::arg("direction"),
    py::arg("options"),
    py::arg("settings"));
}
} // namespace python
} // namespace colorvol
