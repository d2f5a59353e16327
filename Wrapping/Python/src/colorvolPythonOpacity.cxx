/*=========================================================================
 *
 *  colorvol's Python bindings: the color distance gradient, the gradient dot products and the
 *  opacity of every transfer function (ColorDistanceGradientFilter, GradientDotOpacityFilter,
 *  PhotographicOpacityImageFilter; for 8-bit RGB the tool's own opacity settings).
 *
 *=========================================================================*/
#include "colorvolPythonArrays.h"
#include "colorvolPythonModule.h"
#include "colorvolPythonRun.h"

#include "colorvolInput.h"

#include "itkColorDistanceGradientFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkPhotographicOpacityImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"

#include <pybind11/stl.h>

namespace colorvol
{
namespace python
{
namespace
{
using Gradient = itk::Vector<float, 3>;
using GradientVolume = itk::Image<Gradient, 3>;
using OpacityVolume = itk::Image<float, 3>;

template <typename TIn>
py::array
DistanceGradient(const py::array & image,
                 const Geometry & g,
                 const std::array<double, 3> & weights,
                 bool useSpacing,
                 const py::object & progress)
{
  using InputImage = itk::Image<itk::Vector<TIn, 3>, 3>;
  const auto in = Contiguous<TIn>(image);
  auto filter = itk::ColorDistanceGradientFilter<InputImage, GradientVolume>::New();
  filter->SetInput(ImageOver<InputImage>(in, VolumeShape(in, 3, "color_distance_gradient"), g));
  typename decltype(filter)::ObjectType::WeightsType w;
  for (unsigned int c = 0; c < 3; ++c)
  {
    w[c] = weights[c];
  }
  filter->SetChannelWeights(w);
  filter->SetUseImageSpacing(useSpacing);
  Run(filter, progress);
  GradientVolume::Pointer out = filter->GetOutput();
  out->DisconnectPipeline();
  return ArrayOf<float>(out.GetPointer(), 3);
}

itk::GradientDotOpacityFilterEnums::Mode
ModeByName(const std::string & mode)
{
  using Mode = itk::GradientDotOpacityFilterEnums::Mode;
  if (mode == "eq16" || mode == "angular-difference")
  {
    return Mode::AngularDifference;
  }
  if (mode == "eq17" || mode == "weighted-angular-difference")
  {
    return Mode::WeightedAngularDifference;
  }
  if (mode == "eq18" || mode == "weighted-alignment")
  {
    return Mode::WeightedAlignment;
  }
  throw ArgumentError("mode expects one of eq16 (angular-difference), eq17 (weighted-angular-difference), eq18 "
                      "(weighted-alignment), got '" +
                      mode + "'");
}

/** The opacity of 8-bit RGB as colorvol opacity computes it: the tool's settings from the same
 * option values, the same filter and the same specimen mask. */
py::tuple
ToolOpacity(const py::array & rgb,
            const Geometry & g,
            const Arguments & a,
            bool withGradient,
            const py::object & progress)
{
  const auto in = Contiguous<uint8_t>(rgb);
  const auto image = ImageOver<RGBImage>(in, VolumeShape(in, 3, "opacity"), g);
  OpacitySettings settings;
  {
    py::gil_scoped_release release;
    settings = ReadOpacitySettings(a, image);
  }
  auto filter = MakeOpacityFilter(image, settings);
  filter->SetProduceGradient(withGradient && itk::PhotographicTransferFunction::UsesGradient(settings.tf));
  const auto masked = MaskedOpacity(filter, settings);
  Run(masked, progress, { filter.GetPointer() });
  FloatImage::Pointer out = masked->GetOutput();
  out->DisconnectPipeline();
  py::object gradient = py::none();
  if (filter->GetProduceGradient())
  {
    GradientImage::Pointer gi = filter->GetGradientOutput();
    gi->DisconnectPipeline();
    gradient = ArrayOf<float>(gi.GetPointer(), 3);
  }
  return py::make_tuple(ArrayOf<float>(out.GetPointer(), 0), gradient);
}

/** 16-bit and float RGB: PhotographicOpacityImageFilter with a background color (or none). */
template <typename TIn>
py::tuple
FilterOpacity(const py::array & rgb,
              const Geometry & g,
              const std::string & tf,
              const py::object & scale,
              double exponent,
              const py::object & background,
              double tolerance,
              const itk::ColorProfile & profile,
              bool withGradient,
              const py::object & progress)
{
  using InputImage = itk::Image<itk::RGBPixel<TIn>, 3>;
  const auto in = Contiguous<TIn>(rgb);
  auto filter = itk::PhotographicOpacityImageFilter<InputImage, OpacityVolume>::New();
  filter->SetInput(ImageOver<InputImage>(in, VolumeShape(in, 3, "opacity"), g));
  filter->SetTransferFunctionByName(tf);
  filter->SetProfile(profile);
  if (!scale.is_none())
  {
    filter->SetScale(scale.cast<double>());
  }
  filter->SetExponent(exponent);
  if (!background.is_none())
  {
    const auto c = background.cast<std::array<double, 3>>();
    itk::RGBPixel<unsigned char> b;
    for (unsigned int k = 0; k < 3; ++k)
    {
      if (!(c[k] >= 0.0 && c[k] <= 255.0))
      {
        throw ArgumentError("background expects 8-bit sRGB values in 0..255, got " +
                            std::string(py::str(py::repr(background))));
      }
      b[k] = static_cast<unsigned char>(std::lround(c[k]));
    }
    filter->SetBackgroundRGB(b);
    filter->SetBackgroundTolerance(tolerance);
    filter->SuppressBackgroundOn();
  }
  filter->SetProduceGradient(withGradient &&
                             itk::PhotographicTransferFunction::UsesGradient(filter->GetTransferFunction()));
  Run(filter, progress);
  OpacityVolume::Pointer out = filter->GetOutput();
  out->DisconnectPipeline();
  py::object gradient = py::none();
  if (filter->GetProduceGradient())
  {
    GradientVolume::Pointer gi = filter->GetGradientOutput();
    gi->DisconnectPipeline();
    gradient = ArrayOf<float>(gi.GetPointer(), 3);
  }
  return py::make_tuple(ArrayOf<float>(out.GetPointer(), 0), gradient);
}
/** colorvol.opacity: 8-bit sRGB through the tool's settings (its options, its messages, the same
 * bits as colorvol opacity), other input through PhotographicOpacityImageFilter. */
py::tuple
Opacity(const py::array & rgb,
        const std::string & tf,
        const py::object & scale,
        double exponent,
        const py::object & background,
        double tolerance,
        const std::string & specimen,
        const std::string & profile,
        const py::object & spacing,
        const py::object & origin,
        const py::object & direction,
        bool withGradient,
        const py::object & progress)
{
  const auto g = ReadGeometry(spacing, origin, direction);
  const auto component = ComponentOf(rgb, "opacity's rgb");
  const bool named = py::isinstance<py::str>(background);
  if (component == Component::UInt8 && profile == "srgb")
  {
    // The tool's path: its options, its messages, the same bits as colorvol opacity.
    Arguments a;
    a.values["--tf"] = { tf };
    if (!scale.is_none())
    {
      a.values["--scale"] = { std::string(py::str(py::repr(py::float_(scale)))) };
    }
    a.values["--exponent"] = { std::string(py::str(py::repr(py::float_(exponent)))) };
    a.values["--background-tolerance"] = { std::string(py::str(py::repr(py::float_(tolerance)))) };
    a.values["--specimen"] = { specimen };
    if (background.is_none())
    {
      a.values["--background"] = { "none" };
    }
    else if (named)
    {
      a.values["--background"] = { background.cast<std::string>() };
    }
    else
    {
      const auto c = background.cast<std::array<double, 3>>();
      a.values["--background"] = { std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) };
    }
    return ToolOpacity(rgb, g, a, withGradient, progress);
  }
  py::object color = background;
  if (named)
  {
    // The tool's named colors; the medium models need 8-bit sRGB.
    const auto b = background.cast<std::string>();
    const auto blue = itk::PhotographicPhantomImageSource<RGBImage>::MediumColor();
    if (b == "none")
    {
      color = py::none();
    }
    else if (b == "white" || b == "blue")
    {
      color = b == "white" ? py::make_tuple(255, 255, 255) : py::make_tuple(blue[0], blue[1], blue[2]);
    }
    else
    {
      throw ArgumentError("background='" + b + "' is for 8-bit sRGB input (dtype uint8, profile 'srgb'); give " +
                          "this input a color (R, G, B in 0..255), 'white', 'blue' or None");
    }
  }
  const auto p = ProfileByName(profile, 2.2);
  switch (component)
  {
    case Component::UInt8:
      return FilterOpacity<uint8_t>(rgb, g, tf, scale, exponent, color, tolerance, p, withGradient, progress);
    case Component::UInt16:
      return FilterOpacity<uint16_t>(rgb, g, tf, scale, exponent, color, tolerance, p, withGradient, progress);
    case Component::Float32:
      return FilterOpacity<float>(rgb, g, tf, scale, exponent, color, tolerance, p, withGradient, progress);
    default:
      throw ArgumentError("opacity's rgb has dtype " + DtypeName(rgb) + "; expected uint8, uint16 or float32", true);
  }
}
} // namespace

void
AddOpacity(py::module_ & m)
{
  m.def(
    "color_distance_gradient",
    [](const py::array & image,
       const py::object & spacing,
       const py::object & origin,
       const py::object & direction,
       const std::array<double, 3> & weights,
       bool useSpacing,
       const py::object & progress) {
      const auto g = ReadGeometry(spacing, origin, direction);
      switch (ComponentOf(image, "color_distance_gradient's image"))
      {
        case Component::UInt8:
          return DistanceGradient<uint8_t>(image, g, weights, useSpacing, progress);
        case Component::UInt16:
          return DistanceGradient<uint16_t>(image, g, weights, useSpacing, progress);
        case Component::Float32:
          return DistanceGradient<float>(image, g, weights, useSpacing, progress);
        default:
          return DistanceGradient<double>(image, g, weights, useSpacing, progress);
      }
    },
    py::arg("image"),
    py::arg("spacing"),
    py::arg("origin"),
    py::arg("direction"),
    py::arg("weights"),
    py::arg("use_spacing"),
    py::arg("progress"));
  m.def(
    "gradient_dot_opacity",
    [](const py::array & gradient,
       const std::string & mode,
       const py::object & spacing,
       const py::object & origin,
       const py::object & direction,
       const py::object & progress) {
      const auto g = ReadGeometry(spacing, origin, direction);
      if (ComponentOf(gradient, "gradient_dot_opacity's gradient") != Component::Float32)
      {
        throw ArgumentError("gradient_dot_opacity's gradient has dtype " + DtypeName(gradient) +
                              "; expected float32 (color_distance_gradient's output)",
                            true);
      }
      const auto in = Contiguous<float>(gradient);
      auto filter = itk::GradientDotOpacityFilter<GradientVolume, OpacityVolume>::New();
      filter->SetInput(ImageOver<GradientVolume>(in, VolumeShape(in, 3, "gradient_dot_opacity"), g));
      filter->SetMode(ModeByName(mode));
      Run(filter, progress);
      OpacityVolume::Pointer out = filter->GetOutput();
      out->DisconnectPipeline();
      return ArrayOf<float>(out.GetPointer(), 0);
    },
    py::arg("gradient"),
    py::arg("mode"),
    py::arg("spacing"),
    py::arg("origin"),
    py::arg("direction"),
    py::arg("progress"));
  m.def("opacity",
        &Opacity,
        py::arg("rgb"),
        py::arg("tf"),
        py::arg("scale"),
        py::arg("exponent"),
        py::arg("background"),
        py::arg("background_tolerance"),
        py::arg("specimen"),
        py::arg("profile"),
        py::arg("spacing"),
        py::arg("origin"),
        py::arg("direction"),
        py::arg("return_gradient"),
        py::arg("progress"));
}
} // namespace python
} // namespace colorvol
