/*=========================================================================
 *
 *  colorvol's Python bindings: the volumes in (the procedural phantom, slice stacks and volume
 *  files as the tool reads them) and the files out (renderings in their format's alpha convention,
 *  volumes), every write atomic.
 *
 *=========================================================================*/
#include "colorvolPythonArrays.h"
#include "colorvolPythonModule.h"
#include "colorvolPythonRun.h"

#include "colorvolInput.h"

#include "itkAtomicImageFileWriter.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkRenderingFileWriter.h"

#include <pybind11/stl.h>

namespace colorvol
{
namespace python
{
namespace
{
using LabelImage = itk::Image<unsigned char, 3>;

py::tuple
Phantom(const std::array<double, 3> & size,
        const Geometry & g,
        uint32_t seed,
        double noise,
        double fibrePeriod,
        bool labels,
        const py::object & progress)
{
  using Source = itk::PhotographicPhantomImageSource<RGBImage, LabelImage>;
  auto source = Source::New();
  Source::SizeType s;
  Source::SpacingType spacing;
  Source::PointType origin;
  double voxels = 1.0;
  for (unsigned int k = 0; k < 3; ++k)
  {
    if (!(size[k] >= 1.0 && size[k] <= 1e6 && size[k] == std::floor(size[k])))
    {
      throw ArgumentError("phantom's size expects three whole numbers in 1..1000000 (x, y, z), got " +
                          std::to_string(size[k]) + " for axis " + std::to_string(k));
    }
    s[k] = static_cast<itk::SizeValueType>(size[k]);
    voxels *= size[k];
    spacing[k] = g.spacing[k];
    origin[k] = g.origin[k];
  }
  CheckVoxelBudget(voxels, "the phantom");
  source->SetSize(s);
  source->SetSpacing(spacing);
  source->SetOrigin(origin);
  source->SetSeed(seed);
  source->SetNoiseAmplitude(noise);
  source->SetFibrePeriod(fibrePeriod);
  Run(source, progress);
  RGBImage::Pointer rgb = source->GetOutput();
  LabelImage::Pointer label = source->GetLabelOutput();
  rgb->DisconnectPipeline();
  label->DisconnectPipeline();
  return py::make_tuple(ArrayOf<uint8_t>(rgb.GetPointer(), 3),
                        labels ? py::object(ArrayOf<uint8_t>(label.GetPointer(), 0)) : py::object(py::none()),
                        GeometryOf(rgb.GetPointer()));
}

/** \a array (uint8 RGB [z, y, x, 3], float32 [z, y, x] or float32 vectors [z, y, x, 3]) written to
 * \a path atomically. */
void
WriteVolume(const py::array & array, const std::string & path, const Geometry & g)
{
  const auto component = ComponentOf(array, "write_volume's array");
  if (component == Component::UInt8 && array.ndim() == 4)
  {
    const auto a = Contiguous<uint8_t>(array);
    itk::WriteImageFileAtomically(ImageOver<RGBImage>(a, VolumeShape(a, 3, "write_volume"), g).GetPointer(), path);
  }
  else if (component == Component::UInt8)
  {
    const auto a = Contiguous<uint8_t>(array);
    itk::WriteImageFileAtomically(ImageOver<MaskImage>(a, VolumeShape(a, 0, "write_volume"), g).GetPointer(), path);
  }
  else if (component == Component::Float32 && array.ndim() == 4)
  {
    const auto a = Contiguous<float>(array);
    itk::WriteImageFileAtomically(ImageOver<GradientImage>(a, VolumeShape(a, 3, "write_volume"), g).GetPointer(), path);
  }
  else if (component == Component::Float32)
  {
    const auto a = Contiguous<float>(array);
    itk::WriteImageFileAtomically(ImageOver<FloatImage>(a, VolumeShape(a, 0, "write_volume"), g).GetPointer(), path);
  }
  else
  {
    throw ArgumentError("write_volume takes uint8 (z, y, x, 3) RGB, uint8 (z, y, x) labels, float32 (z, y, x) or "
                        "float32 (z, y, x, 3); got dtype " +
                          DtypeName(array),
                        true);
  }
}
} // namespace

void
AddInput(py::module_ & m)
{
  m.def(
    "phantom",
    [](const std::array<double, 3> & size,
       const py::object & spacing,
       const py::object & origin,
       uint32_t seed,
       double noise,
       double fibrePeriod,
       bool labels,
       const py::object & progress) {
      return Phantom(size, ReadGeometry(spacing, origin, py::none()), seed, noise, fibrePeriod, labels, progress);
    },
    py::arg("size"),
    py::arg("spacing"),
    py::arg("origin"),
    py::arg("seed"),
    py::arg("noise"),
    py::arg("fibre_period"),
    py::arg("labels"),
    py::arg("progress"));
  m.def(
    "read_slices",
    [](const std::string & path, const std::map<std::string, std::vector<std::string>> & options) {
      Arguments a;
      a.values = options;
      const auto o = ReadInputOptions(a);
      RGBImage::Pointer image;
      {
        py::gil_scoped_release release;
        image = ReadInput(path, o);
      }
      return py::make_tuple(ArrayOf<uint8_t>(image.GetPointer(), 3), GeometryOf(image.GetPointer()));
    },
    py::arg("path"),
    py::arg("options"));
  m.def(
    "write_rendering",
    [](const py::array & rgba, const std::string & path) {
      if (ComponentOf(rgba, "write_rendering's image") != Component::Float32 || rgba.ndim() != 3 ||
          rgba.shape(2) != 4 || rgba.shape(0) < 1 || rgba.shape(1) < 1)
      {
        throw ArgumentError(
          "write_rendering expects render's float32 (height, width, 4) premultiplied RGBA, got dtype " +
            DtypeName(rgba) + " with " + std::to_string(rgba.ndim()) + " axes",
          true);
      }
      using Rendering = itk::Image<itk::RGBAPixel<float>, 2>;
      const auto a = Contiguous<float>(rgba);
      auto image = Rendering::New();
      Rendering::RegionType region;
      region.SetSize(0, static_cast<itk::SizeValueType>(a.shape(1)));
      region.SetSize(1, static_cast<itk::SizeValueType>(a.shape(0)));
      image->SetRegions(region);
      image->GetPixelContainer()->SetImportPointer(
        reinterpret_cast<itk::RGBAPixel<float> *>(const_cast<float *>(a.data())), region.GetNumberOfPixels(), false);
      py::gil_scoped_release release;
      itk::WriteRenderingAtomically(image.GetPointer(), path);
    },
    py::arg("image"),
    py::arg("path"));
  m.def(
    "write_volume",
    [](const py::array & array,
       const std::string & path,
       const py::object & spacing,
       const py::object & origin,
       const py::object & direction) { WriteVolume(array, path, ReadGeometry(spacing, origin, direction)); },
    py::arg("array"),
    py::arg("path"),
    py::arg("spacing"),
    py::arg("origin"),
    py::arg("direction"));
}
} // namespace python
} // namespace colorvol
