/*=========================================================================
 *
 *  colorvol's Python bindings: a pipeline run with the GIL released, its progress reported.
 *
 *=========================================================================*/
#include "colorvolPythonRun.h"

#include "itkCommand.h"

#include <functional>
#include <memory>

namespace colorvol
{
namespace python
{
void
Run(itk::ProcessObject * last, const py::object & progress, std::vector<itk::ProcessObject *> observed)
{
  if (observed.empty())
  {
    observed.push_back(last);
  }
  // What the observers found (read once the update returns, with the GIL held again).
  struct Shared
  {
    bool failed{ false };
    std::unique_ptr<py::error_already_set> error;
  };
  auto shared = std::make_shared<Shared>();
  const bool report = !progress.is_none();
  std::vector<std::pair<itk::ProcessObject *, unsigned long>> tags;
  for (auto * filter : observed)
  {
    const auto callback = [shared, report, progress, observed, filter](const itk::EventObject &) {
      py::gil_scoped_acquire gil;
      if (shared->failed)
      {
        return;
      }
      try
      {
        if (PyErr_CheckSignals() != 0)
        {
          throw py::error_already_set();
        }
        if (report)
        {
          progress(filter->GetProgress());
        }
      }
      catch (py::error_already_set & e)
      {
        shared->failed = true;
        shared->error = std::make_unique<py::error_already_set>(std::move(e));
        for (auto * f : observed)
        {
          f->AbortGenerateDataOn();
        }
      }
    };
    tags.emplace_back(
      filter, filter->AddObserver(itk::ProgressEvent(), std::function<void(const itk::EventObject &)>(callback)));
  }
  const auto removeObservers = [&tags] {
    for (const auto & t : tags)
    {
      t.first->RemoveObserver(t.second);
    }
  };
  try
  {
    py::gil_scoped_release release;
    last->Update();
  }
  catch (const itk::ProcessAborted &)
  {
    // raised below: the callback's error or the interrupt
  }
  catch (...)
  {
    removeObservers();
    if (shared->error)
    {
      throw *shared->error;
    }
    throw;
  }
  removeObservers();
  if (shared->error)
  {
    throw *shared->error;
  }
}
} // namespace python
} // namespace colorvol
