/*=========================================================================
 *
 *  colorvol's Python bindings: RGB to CIE L*u*v* and back (RGBToLuvImageFilter,
 *  LuvToRGBImageFilter).
 *
 *=========================================================================*/
#include "colorvolPythonArrays.h"
#include "colorvolPythonModule.h"
#include "colorvolPythonRun.h"

#include "itkLuvToRGBImageFilter.h"
#include "itkRGBPixel.h"
#include "itkRGBToLuvImageFilter.h"

namespace colorvol
{
namespace python
{
namespace
{
template <typename TIn, typename TOut>
py::array
RGBToLuv(const py::array & rgb, const itk::ColorProfile & profile, const py::object & progress)
{
  using InputImage = itk::Image<itk::RGBPixel<TIn>, 3>;
  using OutputImage = itk::Image<itk::Vector<TOut, 3>, 3>;
  const auto in = Contiguous<TIn>(rgb);
  auto filter = itk::RGBToLuvImageFilter<InputImage, OutputImage>::New();
  filter->SetInput(ImageOver<InputImage>(in, VolumeShape(in, 3, "rgb_to_luv"), Geometry()));
  filter->SetProfile(profile);
  Run(filter, progress);
  typename OutputImage::Pointer out = filter->GetOutput();
  out->DisconnectPipeline();
  return ArrayOf<TOut>(out.GetPointer(), 3);
}

template <typename TIn, typename TOut>
py::array
LuvToRGB(const py::array & luv, const itk::ColorProfile & profile, const py::object & progress)
{
  using InputImage = itk::Image<itk::Vector<TIn, 3>, 3>;
  using OutputImage = itk::Image<itk::RGBPixel<TOut>, 3>;
  const auto in = Contiguous<TIn>(luv);
  auto filter = itk::LuvToRGBImageFilter<InputImage, OutputImage>::New();
  filter->SetInput(ImageOver<InputImage>(in, VolumeShape(in, 3, "luv_to_rgb"), Geometry()));
  filter->SetProfile(profile);
  Run(filter, progress);
  typename OutputImage::Pointer out = filter->GetOutput();
  out->DisconnectPipeline();
  return ArrayOf<TOut>(out.GetPointer(), 3);
}

template <typename TIn>
py::array
LuvToRGBAs(const py::array & luv, const itk::ColorProfile & profile, Component out, const py::object & progress)
{
  switch (out)
  {
    case Component::UInt8:
      return LuvToRGB<TIn, uint8_t>(luv, profile, progress);
    case Component::UInt16:
      return LuvToRGB<TIn, uint16_t>(luv, profile, progress);
    case Component::Float32:
      return LuvToRGB<TIn, float>(luv, profile, progress);
    default:
      throw ArgumentError("luv_to_rgb's dtype must be uint8, uint16 or float32", true);
  }
}

template <typename TOut>
py::array
RGBToLuvFrom(const py::array & rgb, const itk::ColorProfile & profile, const py::object & progress)
{
  switch (ComponentOf(rgb, "rgb_to_luv's rgb"))
  {
    case Component::UInt8:
      return RGBToLuv<uint8_t, TOut>(rgb, profile, progress);
    case Component::UInt16:
      return RGBToLuv<uint16_t, TOut>(rgb, profile, progress);
    case Component::Float32:
      return RGBToLuv<float, TOut>(rgb, profile, progress);
    default:
      throw ArgumentError("rgb_to_luv's rgb has dtype " + DtypeName(rgb) + "; expected uint8, uint16 or float32", true);
  }
}
} // namespace

itk::ColorProfile
ProfileByName(const std::string & name, double gamma)
{
  if (name == "srgb")
  {
    return itk::ColorProfile::SRGB();
  }
  if (name == "ntsc1953")
  {
    if (!(std::isfinite(gamma) && gamma > 0.0))
    {
      throw ArgumentError("gamma expects a finite number > 0, got " + std::to_string(gamma));
    }
    return itk::ColorProfile::NTSC1953(gamma);
  }
  if (name == "ntsc1953-linear")
  {
    return itk::ColorProfile::NTSC1953Linear();
  }
  throw ArgumentError("profile expects one of srgb, ntsc1953, ntsc1953-linear, got '" + name + "'");
}

void
AddColor(py::module_ & m)
{
  m.def(
    "rgb_to_luv",
    [](const py::array & rgb,
       const std::string & profile,
       double gamma,
       const py::dtype & dtype,
       const py::object & progress) {
      const auto p = ProfileByName(profile, gamma);
      if (dtype.equal(py::dtype::of<float>()))
      {
        return RGBToLuvFrom<float>(rgb, p, progress);
      }
      if (dtype.equal(py::dtype::of<double>()))
      {
        return RGBToLuvFrom<double>(rgb, p, progress);
      }
      throw ArgumentError(
        "rgb_to_luv's dtype must be float32 or float64, got " + std::string(py::str(py::object(dtype))), true);
    },
    py::arg("rgb"),
    py::arg("profile"),
    py::arg("gamma"),
    py::arg("dtype"),
    py::arg("progress"));
  m.def(
    "luv_to_rgb",
    [](const py::array & luv,
       const std::string & profile,
       double gamma,
       const py::dtype & dtype,
       const py::object & progress) {
      const auto p = ProfileByName(profile, gamma);
      const auto out = ComponentOf(py::array(dtype, { 0 }, nullptr), "luv_to_rgb's dtype");
      switch (ComponentOf(luv, "luv_to_rgb's luv"))
      {
        case Component::Float32:
          return LuvToRGBAs<float>(luv, p, out, progress);
        case Component::Float64:
          return LuvToRGBAs<double>(luv, p, out, progress);
        default:
          throw ArgumentError("luv_to_rgb's luv has dtype " + DtypeName(luv) + "; expected float32 or float64", true);
      }
    },
    py::arg("luv"),
    py::arg("profile"),
    py::arg("gamma"),
    py::arg("dtype"),
    py::arg("progress"));
}
} // namespace python
} // namespace colorvol
