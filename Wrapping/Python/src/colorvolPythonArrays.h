/*=========================================================================
 *
 *  colorvol's Python bindings: NumPy arrays as ITK images and back, in ITK's array order
 *  ([z, y, x, channel], as itk.array_from_image and SimpleITK.GetArrayFromImage give), with the
 *  geometry keywords in ITK's (x, y, z) order.
 *
 *=========================================================================*/
#ifndef colorvolPythonArrays_h
#define colorvolPythonArrays_h

#include "itkImage.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <string>

namespace colorvol
{
namespace python
{
namespace py = pybind11;

/** A wrong shape, dtype or value of an argument: ValueError (TypeError for a dtype) with this text. */
struct ArgumentError : std::invalid_argument
{
  ArgumentError(const std::string & what, bool type = false) : std::invalid_argument(what), isType(type) {}
  bool isType;
};

/** spacing, origin and direction in ITK's (x, y, z) order (None: 1, 0 and the identity). */
struct Geometry
{
  std::array<double, 3> spacing{ { 1.0, 1.0, 1.0 } };
  std::array<double, 3> origin{ { 0.0, 0.0, 0.0 } };
  std::array<double, 9> direction{ { 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 } };
};

/** The keywords checked: three finite numbers > 0, three finite numbers, a 3 x 3 matrix (nine
 * finite numbers, rows first) whose determinant is not 0. */
Geometry
ReadGeometry(const py::object & spacing, const py::object & origin, const py::object & direction);

/** The numpy dtype names this module takes, for messages. */
enum class Component
{
  UInt8,
  UInt16,
  Float32,
  Float64
};
/** \a array's component type, or an ArgumentError (TypeError) naming \a what and the dtype. */
Component
ComponentOf(const py::array & array, const std::string & what);
std::string
DtypeName(const py::array & array);

/** \a array as a C-contiguous array of \a T (copied only when it is not one already: a view with
 * other strides, a reversed or a non-native byte order array). */
template <typename T>
py::array_t<T, py::array::c_style>
Contiguous(const py::array & array)
{
  return py::array_t<T, py::array::c_style>::ensure(array);
}

/** The volume shape [z, y, x] of \a array, which must have \a channels channels in a last axis
 * ([z, y, x, c]; 0: a scalar volume [z, y, x]); an ArgumentError naming \a what otherwise. */
std::array<itk::SizeValueType, 3>
VolumeShape(const py::array & array, unsigned int channels, const std::string & what);

/** An ITK image over \a array's buffer (no copy), its region starting at index \a start (x, y,
 * z): \a array must be C-contiguous with sizeof(PixelType) bytes per voxel and outlive the image;
 * the filters only read their inputs. */
template <typename TImage>
typename TImage::Pointer
ImageOver(const py::array & array,
          const std::array<itk::SizeValueType, 3> & zyx,
          const Geometry & g,
          const std::array<itk::IndexValueType, 3> & start = { { 0, 0, 0 } })
{
  static_assert(TImage::ImageDimension == 3, "volumes only");
  auto image = TImage::New();
  typename TImage::RegionType region;
  region.SetIndex({ { start[0], start[1], start[2] } });
  typename TImage::SpacingType spacing;
  typename TImage::PointType origin;
  typename TImage::DirectionType direction;
  for (unsigned int k = 0; k < 3; ++k)
  {
    region.SetSize(k, zyx[2 - k]);
    spacing[k] = g.spacing[k];
    origin[k] = g.origin[k];
    for (unsigned int j = 0; j < 3; ++j)
    {
      direction(k, j) = g.direction[3 * k + j];
    }
  }
  image->SetRegions(region);
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  using Pixel = typename TImage::PixelType;
  image->GetPixelContainer()->SetImportPointer(
    static_cast<Pixel *>(const_cast<void *>(array.data())), region.GetNumberOfPixels(), false);
  return image;
}

/** \a image's buffer as a NumPy array [z, y, x(, c)] (2-D images: [y, x(, c)]) of \a T with
 * \a channels components per pixel (0: scalar), without a copy: the array keeps the image. */
template <typename T, typename TImage>
py::array
ArrayOf(TImage * image, unsigned int channels)
{
  constexpr unsigned int D = TImage::ImageDimension;
  static_assert(D == 2 || D == 3, "images and volumes");
  const auto size = image->GetBufferedRegion().GetSize();
  std::vector<py::ssize_t> shape;
  for (unsigned int k = D; k-- > 0;)
  {
    shape.push_back(static_cast<py::ssize_t>(size[k]));
  }
  if (channels > 0)
  {
    shape.push_back(channels);
  }
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(T);
  for (size_t k = shape.size(); k-- > 0;)
  {
    strides[k] = stride;
    stride *= shape[k];
  }
  auto * keep = new typename TImage::Pointer(image);
  py::capsule owner(keep, [](void * p) { delete static_cast<typename TImage::Pointer *>(p); });
  return py::array(py::dtype::of<T>(), shape, strides, image->GetBufferPointer(), owner);
}

/** The geometry of \a image as the keywords give it: (spacing, origin, direction) in (x, y, z). */
template <typename TImage>
py::tuple
GeometryOf(const TImage * image)
{
  py::tuple spacing(3), origin(3), direction(3);
  for (unsigned int k = 0; k < 3; ++k)
  {
    spacing[k] = image->GetSpacing()[k];
    origin[k] = image->GetOrigin()[k];
    py::tuple row(3);
    for (unsigned int j = 0; j < 3; ++j)
    {
      row[j] = image->GetDirection()(k, j);
    }
    direction[k] = row;
  }
  return py::make_tuple(spacing, origin, direction);
}
} // namespace python
} // namespace colorvol

#endif
