/*=========================================================================
 *
 *  ColorVol: writing outputs so that nothing is lost, shared by the programs.
 *
 *=========================================================================*/
#ifndef ColorVolumeIO_h
#define ColorVolumeIO_h

#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkOpenImageIOImageIO.h"

#include <csignal>
#include <fcntl.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#  define COLORVOL_HAS_SANITIZER 1
#elif defined(__has_feature)
#  if __has_feature(address_sanitizer)
#    define COLORVOL_HAS_SANITIZER 1
#  endif
#endif
#ifndef COLORVOL_HAS_SANITIZER
#  define COLORVOL_HAS_SANITIZER 0
#endif
#if COLORVOL_HAS_SANITIZER
#  include <sanitizer/common_interface_defs.h>
#endif

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace ColorVolumeIO
{
/** The temporary file being written, for the signal handler (empty: none). */
inline char g_Temporary[4096] = { 0 };

inline void
RemoveTemporaryAndReraise(int signal)
{
  if (g_Temporary[0] != '\0')
  {
    ::unlink(g_Temporary); // async-signal-safe
  }
  ::signal(signal, SIG_DFL);
  ::raise(signal);
}

/** On SIGINT, SIGTERM or SIGHUP, removes the temporary file being written before the process ends
 * (the previous output is untouched either way). SIGKILL cannot be caught: it may leave a
 * "*.partial*" file, never a changed output. */
inline void
RemoveTemporaryFilesOnSignals()
{
  for (const int signal : { SIGINT, SIGTERM, SIGHUP })
  {
    struct sigaction action = {};
    action.sa_handler = RemoveTemporaryAndReraise;
    sigemptyset(&action.sa_mask);
    ::sigaction(signal, &action, nullptr);
  }
}

/** Names \a path as the temporary file being written while it lives. */
class TemporaryFileGuard
{
public:
  explicit TemporaryFileGuard(const std::string & path)
  {
    if (path.size() < sizeof(g_Temporary))
    {
      std::memcpy(g_Temporary, path.c_str(), path.size() + 1);
    }
  }
  ~TemporaryFileGuard() { g_Temporary[0] = '\0'; }
  TemporaryFileGuard(const TemporaryFileGuard &) = delete;
  TemporaryFileGuard &
  operator=(const TemporaryFileGuard &) = delete;
};

/** Sends the process's standard error to /dev/null while it lives (restored on destruction).
 * Sanitizer reports still reach the real standard error. */
class QuietStandardError
{
public:
  QuietStandardError()
  {
    std::fflush(stderr);
    m_Saved = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (m_Saved >= 0 && null >= 0)
    {
      ::dup2(null, STDERR_FILENO);
#if COLORVOL_HAS_SANITIZER
      __sanitizer_set_report_fd(reinterpret_cast<void *>(static_cast<std::intptr_t>(m_Saved)));
#endif
    }
    if (null >= 0)
    {
      ::close(null);
    }
  }
  ~QuietStandardError()
  {
    std::fflush(stderr);
    if (m_Saved >= 0)
    {
      ::dup2(m_Saved, STDERR_FILENO);
#if COLORVOL_HAS_SANITIZER
      __sanitizer_set_report_fd(reinterpret_cast<void *>(static_cast<std::intptr_t>(STDERR_FILENO)));
#endif
      ::close(m_Saved);
    }
  }
  QuietStandardError(const QuietStandardError &) = delete;
  QuietStandardError &
  operator=(const QuietStandardError &) = delete;

private:
  int m_Saved{ -1 };
};

/** Writes \a image to a temporary name in the destination folder (keeping the extension, which
 * picks the format), reads it back and checks it, then renames it into place: a failure or a kill
 * never leaves a partial file nor destroys the previous one. The check is needed because some ITK
 * 5.2 writers do not report a write that fails part-way (disk full, file-size limit): MetaIO then
 * leaves a short file and reports success. Lossless formats must read back bit-identical; lossy
 * ones (JPEG) must read back at the same size. PNGs and JPEGs are written and read back through
 * OpenImageIO: ITK 5.2's PNG writer corrupts the heap when libpng reports a write error (a crash
 * while unwinding) and its JPEG reader crashes on a corrupt (e.g. short) file, where OpenImageIO
 * reports the error. */
template <typename TImage>
void
WriteAtomically(const TImage * image, const std::string & path, bool compress = true)
{
  const std::string::size_type dot = path.find_last_of('.');
  const std::string temporary =
    dot == std::string::npos ? path + ".partial" : path.substr(0, dot) + ".partial" + path.substr(dot);
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  for (char & c : ext)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  auto writer = itk::ImageFileWriter<TImage>::New();
  writer->SetInput(image);
  writer->SetFileName(temporary);
  writer->SetUseCompression(compress);
  const bool png = ext == ".png";
  const bool viaOpenImageIO = png || ext == ".jpg" || ext == ".jpeg";
  if (png)
  {
    using Component = typename itk::NumericTraits<typename TImage::PixelType>::ValueType;
    if (TImage::ImageDimension != 2)
    {
      throw std::runtime_error("cannot write '" + path + "': PNG holds 2-D images and this is a " +
                               std::to_string(TImage::ImageDimension) + "-D volume (write .mha, .nrrd or .nii.gz)");
    }
    if (!std::is_same<Component, unsigned char>::value && !std::is_same<Component, unsigned short>::value)
    {
      throw std::runtime_error("cannot write '" + path +
                               "': PNG holds 8- and 16-bit integers and these pixels are not (write .tif or .exr)");
    }
  }
  if (viaOpenImageIO)
  {
    writer->SetImageIO(itk::OpenImageIOImageIO::New());
  }

  const TemporaryFileGuard guard(temporary);
  try
  {
    writer->Update();
    bool complete = false;
    try
    {
      // Libraries print their own diagnostics about a short file (libpng: "IDAT: Read error"); the
      // one line that matters is the error below.
      const QuietStandardError quiet;
      auto reader = itk::ImageFileReader<TImage>::New();
      reader->SetFileName(temporary);
      if (viaOpenImageIO)
      {
        reader->SetImageIO(itk::OpenImageIOImageIO::New());
      }
      reader->Update();
      const TImage * back = reader->GetOutput();
      const auto region = image->GetBufferedRegion();
      const bool lossy = ext == ".jpg" || ext == ".jpeg";
      complete = back->GetLargestPossibleRegion().GetSize() == region.GetSize();
      if (complete && !lossy && image->GetBufferedRegion() == image->GetLargestPossibleRegion())
      {
        complete = std::memcmp(back->GetBufferPointer(),
                               image->GetBufferPointer(),
                               region.GetNumberOfPixels() * sizeof(typename TImage::PixelType)) == 0;
      }
    }
    catch (const itk::ExceptionObject &)
    {
      complete = false;
    }
    if (!complete)
    {
      throw std::runtime_error("cannot write '" + path +
                               "': the written file does not read back complete "
                               "(disk full or file too large?)");
    }
  }
  catch (...)
  {
    std::remove(temporary.c_str());
    throw;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
  {
    std::remove(temporary.c_str());
    throw std::runtime_error("cannot rename " + temporary + " to " + path);
  }
}
/** Writes \a text to \a path the same way: a temporary file in the destination folder, renamed
 * into place when complete. */
inline void
WriteTextAtomically(const std::string & text, const std::string & path)
{
  const std::string temporary = path + ".partial";
  {
    std::ofstream f(temporary);
    f << text;
    f.flush();
    if (!f)
    {
      f.close();
      std::remove(temporary.c_str());
      throw std::runtime_error("cannot write " + path);
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
  {
    std::remove(temporary.c_str());
    throw std::runtime_error("cannot rename " + temporary + " to " + path);
  }
}
} // namespace ColorVolumeIO

#endif
