/*=========================================================================
 *
 *  colorvol's Python bindings: running a pipeline with the GIL released, its ITK progress
 *  reported to an optional Python callback, Ctrl-C and a callback's exception aborting it.
 *
 *=========================================================================*/
#ifndef colorvolPythonRun_h
#define colorvolPythonRun_h

#include "itkProcessObject.h"

#include <pybind11/pybind11.h>

#include <vector>

namespace colorvol
{
namespace python
{
namespace py = pybind11;

/** Updates \a last (the pipeline's end) with the GIL released. \a progress (None, or a callable
 * taking the fraction done in [0, 1]) hears \a observed's ITK progress (default: \a last's), in
 * the thread ITK reports it from, with the GIL held. A KeyboardInterrupt (Ctrl-C) or an exception
 * the callback raises aborts the filters (ITK's AbortGenerateData) and is raised again here; an
 * itk::ExceptionObject becomes ValueError with its message in one line. */
void
Run(itk::ProcessObject * last, const py::object & progress, std::vector<itk::ProcessObject *> observed = {});
} // namespace python
} // namespace colorvol

#endif
