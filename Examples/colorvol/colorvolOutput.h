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
#include "itkRenderingFileWriter.h"
#include "itkCommand.h"
#include "itkImageFileChecks.h"

#include <chrono>
#include <string>
#include <vector>

namespace colorvol
{
/** The -o path of \a a: required, not the input nor one of its slices, in a folder that exists and
 * where a file can be created. */
std::string
OutputPath(const Arguments & a, const std::string & input = "");

/** OutputPath for another option's file (\a option is its name, e.g. --gradient). */
std::string
OptionOutputPath(const Arguments & a, const std::string & option, const std::string & input = "");

/** A Failure, before any work, when \a path's format holds only 2-D images (PNG, JPEG), the
 * message the writer would give. */
void
CheckVolumeOutput(const std::string & path);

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

/** Writes the premultiplied float rendering \a image to \a path in its format's alpha convention
 * (itk::WriteRenderingAtomically). */
template <typename TImage>
void
WriteRendering(const TImage * image, const std::string & path)
{
  try
  {
    itk::WriteRenderingAtomically(image, path);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
}

/** One progress bar on standard error for a whole command: its phases in order (a name and a
 * share of the job's time each); every observed filter reports into its phase, and the bar shows
 * the phase's name, the job's percentage and, once a second has passed, the time left at the pace
 * so far. A bar that goes back (a phase reported again) holds its place. At most one job is
 * current (Current()), so that the readers and filters built deep in the tool join its bar. */
class JobProgress
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(JobProgress);

  struct Phase
  {
    std::string name;
    double share;
  };
  JobProgress(std::string label, std::vector<Phase> phases);
  /** Ends the bar's line when the job finished; erases the bar when it did not (an error follows). */
  ~JobProgress();

  /** The running command's job, or nullptr (none, or --quiet). */
  static JobProgress *
  Current();

  /** Replaces the phases from \a first on (once the job knows how it will run), their shares
   * scaled into what the earlier phases leave. */
  void
  ReplacePhases(size_t first, std::vector<Phase> phases);
  /** Reports \a filter's ITK progress as phase \a phase's (a name given at construction). */
  void
  Observe(itk::ProcessObject * filter, const std::string & phase);
  /** Phase \a phase is \a fraction done. */
  void
  Report(size_t phase, double fraction);
  size_t
  GetNumberOfPhases() const
  {
    return m_Phases.size();
  }
  /** The job is done: the bar shows 100%. */
  void
  Finish();
  /** A line of its own (what the job found), above the bar, which the next report redraws. */
  void
  Note(const std::string & line);

private:
  std::string m_Label;
  std::vector<Phase> m_Phases;
  std::chrono::steady_clock::time_point m_Start;
  double m_Done{ 0.0 };
  int m_LastPercent{ -1 };
  size_t m_LastPhase{ size_t(-1) };
  long m_LastSecondsLeft{ -1 };
  bool m_Open{ false };
  size_t m_Width{ 0 };
};

} // namespace colorvol

#endif
