/*=========================================================================
 *
 *  colorvol's Python bindings: the arrays' checks and the geometry keywords.
 *
 *=========================================================================*/
#include "colorvolPythonArrays.h"

#include <cmath>
#include <sstream>

namespace colorvol
{
namespace python
{
namespace
{
/** \a value as \a count finite numbers (a sequence or an array), or an ArgumentError naming \a what. */
std::vector<double>
Numbers(const py::object & value, size_t count, const std::string & what)
{
  std::vector<double> out;
  try
  {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
    if (!a || size_t(a.size()) != count)
    {
      throw ArgumentError("");
    }
    out.assign(a.data(), a.data() + count);
  }
  catch (const std::exception &)
  {
    throw ArgumentError(what + " expects " + std::to_string(count) + " numbers, got " +
                        std::string(py::str(py::repr(value))));
  }
  for (double v : out)
  {
    if (!std::isfinite(v))
    {
      throw ArgumentError(what + " expects finite numbers, got " + std::string(py::str(py::repr(value))));
    }
  }
  return out;
}
} // namespace

Geometry
ReadGeometry(const py::object & spacing, const py::object & origin, const py::object & direction)
{
  Geometry g;
  if (!spacing.is_none())
  {
    const auto s = Numbers(spacing, 3, "spacing");
    for (unsigned int k = 0; k < 3; ++k)
    {
      if (!(s[k] > 0.0))
      {
        throw ArgumentError("spacing expects numbers > 0, got " + std::string(py::str(py::repr(spacing))));
      }
      g.spacing[k] = s[k];
    }
  }
  if (!origin.is_none())
  {
    const auto o = Numbers(origin, 3, "origin");
    std::copy(o.begin(), o.end(), g.origin.begin());
  }
  if (!direction.is_none())
  {
    const auto d = Numbers(direction, 9, "direction (3 x 3, rows first)");
    const double det =
      d[0] * (d[4] * d[8] - d[5] * d[7]) - d[1] * (d[3] * d[8] - d[5] * d[6]) + d[2] * (d[3] * d[7] - d[4] * d[6]);
    if (!(std::abs(det) > 1e-12))
    {
      throw ArgumentError("direction is singular (determinant " + std::to_string(det) + ")");
    }
    std::copy(d.begin(), d.end(), g.direction.begin());
  }
  return g;
}

std::string
DtypeName(const py::array & array)
{
  return std::string(py::str(py::object(array.dtype())));
}

Component
ComponentOf(const py::array & array, const std::string & what)
{
  const auto dt = array.dtype();
  if (dt.is(py::dtype::of<uint8_t>()) || dt.equal(py::dtype::of<uint8_t>()))
  {
    return Component::UInt8;
  }
  if (dt.equal(py::dtype::of<uint16_t>()))
  {
    return Component::UInt16;
  }
  if (dt.equal(py::dtype::of<float>()))
  {
    return Component::Float32;
  }
  if (dt.equal(py::dtype::of<double>()))
  {
    return Component::Float64;
  }
  throw ArgumentError(what + " has dtype " + DtypeName(array) + "; expected uint8, uint16, float32 or float64", true);
}

std::array<itk::SizeValueType, 3>
VolumeShape(const py::array & array, unsigned int channels, const std::string & what)
{
  const auto n = static_cast<unsigned int>(array.ndim());
  const bool ok = channels == 0 ? n == 3 : (n == 4 && array.shape(3) == py::ssize_t(channels));
  std::ostringstream shape;
  shape << "(";
  for (unsigned int k = 0; k < n; ++k)
  {
    shape << (k ? ", " : "") << array.shape(k);
  }
  shape << (n == 1 ? ",)" : ")");
  if (!ok)
  {
    throw ArgumentError(what + " expects an array of shape " +
                        (channels == 0 ? std::string("(z, y, x)") : "(z, y, x, " + std::to_string(channels) + ")") +
                        ", got shape " + shape.str());
  }
  std::array<itk::SizeValueType, 3> zyx;
  for (unsigned int k = 0; k < 3; ++k)
  {
    if (array.shape(k) < 1)
    {
      throw ArgumentError(what + " is empty (shape " + shape.str() + ")");
    }
    zyx[k] = static_cast<itk::SizeValueType>(array.shape(k));
  }
  return zyx;
}
} // namespace python
} // namespace colorvol
