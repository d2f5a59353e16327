/*=========================================================================
 *
 *  colorvol's Python bindings: the extension module _colorvol, its errors as Python's.
 *
 *=========================================================================*/
#include "colorvolPythonArrays.h"
#include "colorvolPythonModule.h"

#include "colorvolArguments.h"
#include "colorvolInput.h"

#include "itkImageFileChecks.h"
#include "itkMultiThreaderBase.h"
#include "itkPhotographicTransferFunction.h"

#include <pybind11/stl.h>

PYBIND11_MODULE(_colorvol, m)
{
  namespace py = pybind11;
  using namespace colorvol::python;
  m.doc() = "colorvol's C++ filters; use the package colorvol, which documents them";
  // Every error the C++ side gives, in its own words, as the Python error it is.
  py::register_exception_translator([](std::exception_ptr p) {
    try
    {
      if (p)
      {
        std::rethrow_exception(p);
      }
    }
    catch (const ArgumentError & e)
    {
      PyErr_SetString(e.isType ? PyExc_TypeError : PyExc_ValueError, e.what());
    }
    catch (const itk::ExceptionObject & e)
    {
      PyErr_SetString(PyExc_ValueError, itk::ImageFileChecks::OneLine(e).c_str());
    }
    catch (const colorvol::UsageError & e)
    {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
    catch (const colorvol::Failure & e)
    {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  AddColor(m);
  AddOpacity(m);
  AddRender(m);
  AddInput(m);
  m.def("transfer_functions", [] { return itk::PhotographicTransferFunction::Names(); });
  m.def(
    "default_scale",
    [](const std::string & name) {
      colorvol::TransferFunctionEnum tf;
      if (!itk::PhotographicTransferFunction::FromName(name, tf))
      {
        throw ArgumentError("unknown transfer function '" + name + "'");
      }
      return itk::PhotographicTransferFunction::DefaultScale(tf);
    },
    py::arg("tf"));
  m.def("set_number_of_threads", [](int n) {
    if (n < 1 || n > int(ITK_MAX_THREADS))
    {
      throw ArgumentError("threads expects 1.." + std::to_string(ITK_MAX_THREADS) + ", got " + std::to_string(n));
    }
    itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(n);
    itk::MultiThreaderBase::SetGlobalMaximumNumberOfThreads(
      std::max<int>(n, itk::MultiThreaderBase::GetGlobalMaximumNumberOfThreads()));
  });
  m.def("get_number_of_threads", [] { return itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads(); });
}
