/*=========================================================================
 *
 *  colorvol: where the outputs go (checked before any work), how they are written, and the
 *  progress bar.
 *
 *=========================================================================*/
#ifndef colorvolOutput_h
#define colorvolOutput_h

#include "colorvolArguments.h"

#include "itkAtomicImageFileWriter.h"
#include "itkCommand.h"
#include "itkImageFileChecks.h"

#include <string>

namespace colorvol
{
/** The -o path of \a a: required, not the input nor one of its slices, in a folder that exists and
 * where a file can be created. */
std::string
OutputPath(const Arguments & a, const std::string & input = "");

/** OutputPath for another option's file (\a option is its name, e.g. --gradient). */
std::string
OptionOutputPath(const Arguments & a, const std::string & option, const std::string & input = "");

/** Whether \a path is a folder. */
bool
IsDirectory(const std::string & path);

/** Writes \a image to \a path atomically (itk::AtomicImageFileWriter) and prints the path. */
template <typename TImage>
void
Write(const TImage * image, const std::string & path)
{
  try
  {
    itk::WriteImageFileAtomically(image, path);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
}

/** A progress bar on standard error from ITK progress events. */
class ProgressBar : public itk::Command
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ProgressBar);
  using Self = ProgressBar;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);

  std::string label;

  void
  Execute(itk::Object * caller, const itk::EventObject & event) override
  {
    Execute(static_cast<const itk::Object *>(caller), event);
  }
  void
  Execute(const itk::Object * caller, const itk::EventObject & event) override;

protected:
  ProgressBar() = default;

private:
  int m_Last{ -1 };
};
} // namespace colorvol

#endif
