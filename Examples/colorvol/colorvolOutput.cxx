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
#include <iostream>
#include <sys/stat.h>
#include <unistd.h>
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

std::string
OptionOutputPath(const Arguments & a, const std::string & option, const std::string & input)
{
  Arguments only;
  only.values["-o"].push_back(a.Get(option));
  return OutputPath(only, input);
}

void
ProgressBar::Execute(const itk::Object * caller, const itk::EventObject & event)
{
  if (itk::ProgressEvent().CheckEvent(&event))
  {
    const int percent = int(100.0f * static_cast<const itk::ProcessObject *>(caller)->GetProgress());
    if (percent != m_Last)
    {
      m_Last = percent;
      std::cerr << "\r" << label << " [" << std::string(percent / 5, '#') << std::string(20 - percent / 5, ' ') << "] "
                << percent << "%" << (percent >= 100 ? "\n" : "") << std::flush;
    }
  }
}
} // namespace colorvol
