/*=========================================================================
 *
 *  colorvol's Python bindings: the parts of the extension module _colorvol (the functions the
 *  package colorvol wraps with its keywords and documentation).
 *
 *=========================================================================*/
#ifndef colorvolPythonModule_h
#define colorvolPythonModule_h

#include "itkColorProfile.h"

#include <pybind11/pybind11.h>

#include <string>

namespace colorvol
{
namespace python
{
namespace py = pybind11;

/** "srgb", "ntsc1953" (with \a gamma) or "ntsc1953-linear". */
itk::ColorProfile
ProfileByName(const std::string & name, double gamma);

/** rgb_to_luv, luv_to_rgb. */
void
AddColor(py::module_ & m);
/** color_distance_gradient, gradient_dot_opacity, opacity. */
void
AddOpacity(py::module_ & m);
/** render. */
void
AddRender(py::module_ & m);
/** phantom, read_slices, write_rendering, write_volume. */
void
AddInput(py::module_ & m);
} // namespace python
} // namespace colorvol

#endif
