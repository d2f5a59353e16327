/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkAtomicImageFileWriter_h
#define itkAtomicImageFileWriter_h

#include "itkImageFileChecks.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkOpenImageIOImageIO.h"
#include "itkQuietStandardError.h"

#include <cctype>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <type_traits>
#include <unistd.h>

namespace itk
{
namespace AtomicWriteDetail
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

/** \a path with ".partial" before its extension (the extension picks the format). */
inline std::string
TemporaryName(const std::string & path)
{
  const std::string::size_type dot = path.find_last_of('.');
  const std::string::size_type slash = path.find_last_of('/');
  return dot == std::string::npos || (slash != std::string::npos && dot < slash)
           ? path + ".partial"
           : path.substr(0, dot) + ".partial" + path.substr(dot);
}

inline std::string
LowerExtension(const std::string & path)
{
  const std::string::size_type dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  for (char & c : ext)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return ext;
}

[[noreturn]] inline void
Fail(const std::string & message)
{
  throw ExceptionObject(__FILE__, __LINE__, message, "itk::AtomicImageFileWriter");
}
} // namespace AtomicWriteDetail

/** \class AtomicImageFileWriter
 * \brief An ImageFileWriter whose file appears complete or not at all: the image is written to a
 * temporary name in the destination folder (keeping the extension, which picks the format), read
 * back and checked, then renamed into place, so that a failure or a kill never leaves a partial
 * file and never destroys the previous one.
 *
 * The check is needed because some ITK 5.2 writers do not report a write that fails part-way (disk
 * full, file-size limit): MetaIO then leaves a short file and reports success. Lossless formats
 * must read back bit-identical (when the input is buffered whole), lossy ones (JPEG) at the same
 * size. PNG and JPEG are written and read back through OpenImageIO unless an ImageIO is set: ITK
 * 5.2's PNG writer corrupts the heap when libpng reports a write error, and its JPEG reader
 * crashes on a short file. A PNG name for a 3-D image, or for pixels that are not 8- or 16-bit
 * integers, is refused. Every failure throws an ExceptionObject whose description names the file.
 * RemoveTemporaryFilesOnSignals() makes SIGINT, SIGTERM and SIGHUP remove the temporary file too.
 *
 * \ingroup ColorVolumeIO
 */
template <typename TInputImage>
class ITK_TEMPLATE_EXPORT AtomicImageFileWriter : public ImageFileWriter<TInputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(AtomicImageFileWriter);

  using Self = AtomicImageFileWriter;
  using Superclass = ImageFileWriter<TInputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(AtomicImageFileWriter, ImageFileWriter);

  void
  Write() override;

  /** On SIGINT, SIGTERM or SIGHUP, the temporary file being written is removed before the process
   * ends (process-wide; the previous output is untouched either way). SIGKILL cannot be caught: it
   * may leave a "*.partial*" file, never a changed output. */
  static void
  RemoveTemporaryFilesOnSignals()
  {
    for (const int signal : { SIGINT, SIGTERM, SIGHUP })
    {
      struct sigaction action = {};
      action.sa_handler = AtomicWriteDetail::RemoveTemporaryAndReraise;
      sigemptyset(&action.sa_mask);
      ::sigaction(signal, &action, nullptr);
    }
  }

protected:
  AtomicImageFileWriter() = default;
  ~AtomicImageFileWriter() override = default;

private:
  /** Whether \a temporary reads back as the input (see the class documentation). */
  bool
  ReadsBackComplete(const std::string & temporary, bool viaOpenImageIO, bool lossy);
};

template <typename TInputImage>
void
AtomicImageFileWriter<TInputImage>::Write()
{
  using AtomicWriteDetail::Fail;
  const std::string path = this->GetFileName();
  const std::string temporary = AtomicWriteDetail::TemporaryName(path);
  const std::string ext = AtomicWriteDetail::LowerExtension(path);
  const bool png = ext == ".png";
  if (png)
  {
    using Component = typename NumericTraits<typename TInputImage::PixelType>::ValueType;
    if (TInputImage::ImageDimension != 2)
    {
      Fail("cannot write '" + path + "': PNG holds 2-D images and this is a " +
           std::to_string(TInputImage::ImageDimension) + "-D volume (write .mha, .nrrd or .nii.gz)");
    }
    if (!std::is_same<Component, unsigned char>::value && !std::is_same<Component, unsigned short>::value)
    {
      Fail("cannot write '" + path +
           "': PNG holds 8- and 16-bit integers and these pixels are not (write .tif or .exr)");
    }
  }
  const bool viaOpenImageIO = (png || ext == ".jpg" || ext == ".jpeg") && this->GetImageIO() == nullptr;
  if (viaOpenImageIO)
  {
    this->SetImageIO(OpenImageIOImageIO::New());
  }
  const AtomicWriteDetail::TemporaryFileGuard guard(temporary);
  const auto restore = [&]() {
    this->SetFileName(path);
    if (viaOpenImageIO)
    {
      this->SetImageIO(nullptr);
    }
  };
  this->SetFileName(temporary);
  try
  {
    Superclass::Write();
  }
  catch (const ExceptionObject & e)
  {
    std::remove(temporary.c_str());
    restore();
    Fail("cannot write '" + path + "': " + ImageFileChecks::OneLine(e));
  }
  catch (...)
  {
    std::remove(temporary.c_str());
    restore();
    throw;
  }
  const bool complete = this->ReadsBackComplete(temporary, viaOpenImageIO, ext == ".jpg" || ext == ".jpeg");
  restore();
  if (!complete)
  {
    std::remove(temporary.c_str());
    Fail("cannot write '" + path + "': the written file does not read back complete (disk full or file too large?)");
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
  {
    std::remove(temporary.c_str());
    Fail("cannot rename " + temporary + " to " + path);
  }
}

template <typename TInputImage>
bool
AtomicImageFileWriter<TInputImage>::ReadsBackComplete(const std::string & temporary, bool viaOpenImageIO, bool lossy)
{
  const TInputImage * image = this->GetInput();
  try
  {
    // Libraries print their own diagnostics about a short file (libpng: "IDAT: Read error"); the
    // one line that matters is the caller's.
    const QuietStandardError quiet;
    auto reader = ImageFileReader<TInputImage>::New();
    reader->SetFileName(temporary);
    if (viaOpenImageIO)
    {
      reader->SetImageIO(OpenImageIOImageIO::New());
    }
    reader->Update();
    const TInputImage * back = reader->GetOutput();
    const auto region = image->GetBufferedRegion();
    if (back->GetLargestPossibleRegion().GetSize() != region.GetSize())
    {
      return false;
    }
    if (lossy || image->GetBufferedRegion() != image->GetLargestPossibleRegion())
    {
      return true;
    }
    return std::memcmp(back->GetBufferPointer(),
                       image->GetBufferPointer(),
                       region.GetNumberOfPixels() * sizeof(typename TInputImage::PixelType)) == 0;
  }
  catch (const ExceptionObject &)
  {
    return false;
  }
}

/** Writes \a image to \a path with an AtomicImageFileWriter (compressed where the format can). */
template <typename TImage>
void
WriteImageFileAtomically(const TImage * image, const std::string & path, bool compress = true)
{
  auto writer = AtomicImageFileWriter<TImage>::New();
  writer->SetInput(image);
  writer->SetFileName(path);
  writer->SetUseCompression(compress);
  writer->Update();
}

/** Writes \a text to \a path the same way: a temporary file in the destination folder, renamed
 * into place when complete. */
inline void
WriteTextFileAtomically(const std::string & text, const std::string & path)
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
      AtomicWriteDetail::Fail("cannot write " + path);
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
  {
    std::remove(temporary.c_str());
    AtomicWriteDetail::Fail("cannot rename " + temporary + " to " + path);
  }
}
} // end namespace itk

#endif
