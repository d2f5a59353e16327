/*=========================================================================
 *
 *  colorvol: where the outputs go (checked before any work), how they are written, and the
 *  progress bar.
 *
 *=========================================================================*/
#include "colorvolOutput.h"

#include "itkSliceStackFileNames.h"

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>
#include <vector>

namespace colorvol
{
bool
IsDirectory(const std::string & path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string
OutputPath(const Arguments & a, const std::string & input)
{
  if (!a.Has("-o"))
  {
    throw UsageError("-o OUT is required");
  }
  const std::string out = a.Get("-o");
  if (IsDirectory(out) || (!out.empty() && out.back() == '/'))
  {
    throw Failure("output '" + out + "' is a folder; -o names the file to write (e.g. " +
                  (out.back() == '/' ? out : out + "/") + "out.png)");
  }
  const auto slash = out.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : out.substr(0, std::max<size_t>(slash, 1));
  if (!IsDirectory(folder))
  {
    throw Failure("output folder '" + folder + "' does not exist");
  }
  // access() says yes to root everywhere; creating a file is the real test (read-only mounts, /proc).
  const std::string probe = folder + "/.colorvol-probe-" + std::to_string(::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (::access(folder.c_str(), W_OK) != 0 || fd < 0)
  {
    const std::string why = std::strerror(errno);
    if (fd >= 0)
    {
      ::close(fd);
      ::unlink(probe.c_str());
    }
    throw Failure("output folder '" + folder + "' is not writable (" + why + ")");
  }
  ::close(fd);
  ::unlink(probe.c_str());
  char resolvedOut[PATH_MAX], resolvedIn[PATH_MAX];
  if (!input.empty() && ::realpath(input.c_str(), resolvedIn) && ::realpath(out.c_str(), resolvedOut) &&
      std::string(resolvedIn) == resolvedOut)
  {
    throw Failure("output '" + out + "' is the input; refusing to overwrite it");
  }
  // A stack (folder, glob or pattern): the output must not be one of its slices.
  if (!input.empty() && itk::SliceStackFileNames::IsStack(input) && ::realpath(out.c_str(), resolvedOut))
  {
    auto names = itk::SliceStackFileNames::New();
    names->SetPattern(input);
    std::vector<std::string> slices;
    try
    {
      slices = names->GetFileNames();
    }
    catch (const itk::ExceptionObject & e)
    {
      throw Failure(itk::ImageFileChecks::OneLine(e));
    }
    for (const auto & slice : slices)
    {
      if (::realpath(slice.c_str(), resolvedIn) && std::string(resolvedIn) == resolvedOut)
      {
        throw Failure("output '" + out + "' is one of the input's slices; refusing to overwrite it");
      }
    }
  }
  return out;
}

void
CheckVolumeOutput(const std::string & path)
{
  const std::string ext = itk::AtomicWriteDetail::LowerExtension(path);
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg")
  {
    throw Failure("cannot write '" + path + "': " + (ext == ".png" ? "PNG" : "JPEG") +
                  " holds 2-D images and this is a 3-D volume (write .mha, .nrrd or .nii.gz)");
  }
}

std::string
OptionOutputPath(const Arguments & a, const std::string & option, const std::string & input)
{
  Arguments only;
  only.values["-o"].push_back(a.Get(option));
  return OutputPath(only, input);
}

namespace
{
JobProgress * g_CurrentJob = nullptr;

/** Forwards a filter's progress events to its job's phase. */
class PhaseObserver : public itk::Command
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(PhaseObserver);
  using Self = PhaseObserver;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);

  JobProgress * job{ nullptr };
  size_t phase{ 0 };

  void
  Execute(itk::Object * caller, const itk::EventObject & event) override
  {
    Execute(static_cast<const itk::Object *>(caller), event);
  }
  void
  Execute(const itk::Object * caller, const itk::EventObject & event) override
  {
    if (itk::ProgressEvent().CheckEvent(&event) && g_CurrentJob == job)
    {
      job->Report(phase, static_cast<const itk::ProcessObject *>(caller)->GetProgress());
    }
  }

protected:
  PhaseObserver() = default;
};
} // namespace

JobProgress::JobProgress(std::string label, std::vector<Phase> phases)
  : m_Label(std::move(label)), m_Phases(std::move(phases)), m_Start(std::chrono::steady_clock::now())
{
  double total = 0.0;
  for (const Phase & phase : m_Phases)
  {
    total += phase.share;
  }
  for (Phase & phase : m_Phases)
  {
    phase.share = total > 0.0 ? phase.share / total : 1.0 / double(m_Phases.size());
  }
  g_CurrentJob = this;
}

void
JobProgress::ReplacePhases(size_t first, std::vector<Phase> phases)
{
  first = std::min(first, m_Phases.size());
  double before = 0.0, total = 0.0;
  for (size_t i = 0; i < first; ++i)
  {
    before += m_Phases[i].share;
  }
  for (const Phase & phase : phases)
  {
    total += phase.share;
  }
  m_Phases.resize(first);
  for (Phase & phase : phases)
  {
    phase.share = total > 0.0 ? (1.0 - before) * phase.share / total : 0.0;
    m_Phases.push_back(phase);
  }
}

JobProgress::~JobProgress()
{
  if (m_Open)
  {
    // Done: the bar stays, on a line of its own; failed: it is erased, so that the error is the
    // one line left.
    std::cerr << (m_Done >= 1.0 ? std::string("\n") : "\r" + std::string(m_Width, ' ') + "\r") << std::flush;
  }
  if (g_CurrentJob == this)
  {
    g_CurrentJob = nullptr;
  }
}

void
JobProgress::Note(const std::string & line)
{
  if (m_Open)
  {
    std::cerr << "\r" << std::string(m_Width, ' ') << "\r";
    m_Open = false;
    m_LastPercent = -1; // redrawn at the next report
  }
  std::cerr << line << "\n" << std::flush;
}

JobProgress *
JobProgress::Current()
{
  return g_CurrentJob;
}

void
JobProgress::Observe(itk::ProcessObject * filter, const std::string & phase)
{
  for (size_t i = 0; i < m_Phases.size(); ++i)
  {
    if (m_Phases[i].name == phase)
    {
      auto observer = PhaseObserver::New();
      observer->job = this;
      observer->phase = i;
      filter->AddObserver(itk::ProgressEvent(), observer);
      return;
    }
  }
}

void
JobProgress::Report(size_t phase, double fraction)
{
  if (phase >= m_Phases.size())
  {
    return; // a phase ReplacePhases has dropped
  }
  fraction = std::min(std::max(fraction, 0.0), 1.0);
  double before = 0.0;
  for (size_t i = 0; i < phase && i < m_Phases.size(); ++i)
  {
    before += m_Phases[i].share;
  }
  m_Done = std::max(m_Done, std::min(before + m_Phases[phase].share * fraction, 1.0));
  const int percent = int(100.0 * m_Done + 1e-9);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_Start).count();
  const long left = (m_Done >= 0.01 && elapsed >= 1.0) ? long(std::lround(elapsed * (1.0 - m_Done) / m_Done)) : -1;
  if (percent == m_LastPercent && phase == m_LastPhase && left == m_LastSecondsLeft)
  {
    return;
  }
  m_LastPercent = percent;
  m_LastPhase = phase;
  m_LastSecondsLeft = left;
  std::ostringstream line;
  line << "\r" << m_Label << ": " << m_Phases[phase].name << " [" << std::string(size_t(percent / 5), '#')
       << std::string(size_t(20 - percent / 5), ' ') << "] " << percent << "%";
  if (left >= 0 && percent < 100)
  {
    line << ", " << left / 60 << ":" << (left % 60 < 10 ? "0" : "") << left % 60 << " left";
  }
  line << "      "; // over a longer line before
  m_Width = std::max(m_Width, line.str().size());
  std::cerr << line.str() << std::flush;
  m_Open = true;
}

void
JobProgress::Finish()
{
  if (!m_Phases.empty())
  {
    m_Done = 1.0;
    this->Report(m_Phases.size() - 1, 1.0);
  }
}
} // namespace colorvol
