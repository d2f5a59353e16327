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
#include <cerrno>
#include <fstream>
#include <iterator>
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

/** Whether \a ext is a header whose pixels live in a file of their own (MetaImage .mhd, NRRD .nhdr). */
inline bool
IsDetachedHeader(const std::string & ext)
{
  return ext == ".mhd" || ext == ".nhdr";
}

/** The text of \a path, or "" when it cannot be read. */
inline std::string
ReadText(const std::string & path)
{
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

/** In a detached header's \a text, where the data file's name starts and its length (the value of
 * MetaImage's "ElementDataFile =" or NRRD's "data file:" / "datafile:"); false when it names none
 * or a list of files. */
inline bool
FindDataFileName(const std::string & text, size_t & start, size_t & length)
{
  for (const char * key : { "ElementDataFile", "data file:", "datafile:" })
  {
    size_t at = 0;
    while ((at = text.find(key, at)) != std::string::npos)
    {
      if (at != 0 && text[at - 1] != '\n')
      {
        at += 1;
        continue;
      }
      size_t v = at + std::strlen(key);
      while (v < text.size() && (text[v] == ' ' || text[v] == '=' || text[v] == ':'))
      {
        ++v;
      }
      size_t end = text.find('\n', v);
      end = end == std::string::npos ? text.size() : end;
      while (end > v && (text[end - 1] == '\r' || text[end - 1] == ' '))
      {
        --end;
      }
      const std::string value = text.substr(v, end - v);
      if (value.empty() || value == "LOCAL" || value.rfind("LIST", 0) == 0 || value.find(' ') != std::string::npos ||
          value.find('%') != std::string::npos)
      {
        return false;
      }
      start = v;
      length = end - v;
      return true;
    }
  }
  return false;
}

/** The folder part of \a path with its slash ("" for none). */
inline std::string
FolderOf(const std::string & path)
{
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

/** After a write that threw: the temporary file and, for a detached header, the data file it
 * names or, when the header was not written, the data files its writer makes beside it. */
inline void
RemoveFailedTemporaries(const std::string & temporary, const std::string & ext)
{
  if (IsDetachedHeader(ext))
  {
    const std::string text = ReadText(temporary);
    size_t start = 0, length = 0;
    if (FindDataFileName(text, start, length))
    {
      std::remove((FolderOf(temporary) + text.substr(start, length)).c_str());
    }
    const std::string stem = temporary.substr(0, temporary.size() - ext.size());
    for (const char * data : { ".raw", ".zraw", ".raw.gz", ".img", ".img.gz" })
    {
      std::remove((stem + data).c_str());
    }
  }
  std::remove(temporary.c_str());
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
 * integers, is refused.
 *
 * Detached headers (MetaImage .mhd, NRRD .nhdr): header and data are written under temporary
 * names and checked; the data file is then renamed to its final name (the header's stem with the
 * data's extension, e.g. out.zraw, or out.1.zraw when the previous header names out.zraw), the
 * header rewritten to name it and renamed into place, and the previous data file removed. At every
 * moment the header on disk names a complete data file with a final name, and a write that fails
 * leaves the previous pair byte-identical. Every failure throws an ExceptionObject whose description names the file.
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
  /** A detached header's last steps: \a temporaryData renamed to its final name (the header's stem
   * and the data's extension, or "stem.1.ext" when the previous header names that file), the
   * header at \a temporary rewritten to name it and renamed to \a path, then the previous data
   * file removed. */
  void
  PlaceDataFile(const std::string & path, const std::string & temporary, const std::string & temporaryData);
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
    const QuietStandardError quiet; // MetaIO and libtiff print their own lines; the exception says it once
    Superclass::Write();
  }
  catch (const ExceptionObject & e)
  {
    AtomicWriteDetail::RemoveFailedTemporaries(temporary, ext);
    restore();
    Fail("cannot write '" + path + "': " + ImageFileChecks::OneLine(e));
  }
  catch (...)
  {
    AtomicWriteDetail::RemoveFailedTemporaries(temporary, ext);
    restore();
    throw;
  }
  const bool detached = AtomicWriteDetail::IsDetachedHeader(ext);
  // A detached header's data file, as the writer named it beside the temporary header.
  std::string temporaryData;
  if (detached)
  {
    const std::string text = AtomicWriteDetail::ReadText(temporary);
    size_t start = 0, length = 0;
    if (AtomicWriteDetail::FindDataFileName(text, start, length))
    {
      temporaryData = AtomicWriteDetail::FolderOf(temporary) + text.substr(start, length);
    }
  }
  const auto removeTemporaries = [&]() {
    std::remove(temporary.c_str());
    if (!temporaryData.empty())
    {
      std::remove(temporaryData.c_str());
    }
  };
  const bool complete = this->ReadsBackComplete(temporary, viaOpenImageIO, ext == ".jpg" || ext == ".jpeg");
  restore();
  if (!complete)
  {
    removeTemporaries();
    Fail("cannot write '" + path + "': the written file does not read back as the image that was written");
  }
  if (!temporaryData.empty())
  {
    this->PlaceDataFile(path, temporary, temporaryData);
    return;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
  {
    const std::string why = std::strerror(errno);
    removeTemporaries();
    Fail("cannot rename " + temporary + " to " + path + " (" + why + ")");
  }
}

template <typename TInputImage>
void
AtomicImageFileWriter<TInputImage>::PlaceDataFile(const std::string & path,
                                                  const std::string & temporary,
                                                  const std::string & temporaryData)
{
  using namespace AtomicWriteDetail;
  const auto removeTemporaries = [&]() {
    std::remove(temporary.c_str());
    std::remove(temporaryData.c_str());
  };
  // The data file's final name: the header's stem with the data's extension, or, when the
  // previous header names that very file, the other of two names, so that the previous pair stays
  // whole until the new header replaces the old one.
  const std::string tempName = temporaryData.substr(FolderOf(temporaryData).size());
  const std::string headerStem =
    path.substr(FolderOf(path).size(), path.size() - FolderOf(path).size() - LowerExtension(path).size());
  const std::string tempStem = headerStem + ".partial";
  const std::string dataExtension =
    tempName.rfind(tempStem, 0) == 0
      ? tempName.substr(tempStem.size())
      : tempName.substr(tempName.find('.') == std::string::npos ? tempName.size() : tempName.find('.'));
  std::string previousData;
  {
    const std::string previous = ReadText(path);
    size_t start = 0, length = 0;
    if (!previous.empty() && FindDataFileName(previous, start, length))
    {
      previousData = previous.substr(start, length);
    }
  }
  const std::string first = headerStem + dataExtension, second = headerStem + ".1" + dataExtension;
  const std::string dataName = previousData == first ? second : first;
  const std::string data = FolderOf(path) + dataName;
  // The header, naming the final data file, under the temporary name.
  std::string header = ReadText(temporary);
  size_t start = 0, length = 0;
  if (!FindDataFileName(header, start, length))
  {
    removeTemporaries();
    Fail("cannot write '" + path + "': the written header names no data file");
  }
  header.replace(start, length, dataName);
  {
    std::ofstream f(temporary, std::ios::binary | std::ios::trunc);
    f << header;
    f.flush();
    if (!f)
    {
      f.close();
      removeTemporaries();
      Fail("cannot write '" + path + "': the header could not be written (" + std::strerror(errno) + ")");
    }
  }
  if (std::rename(temporaryData.c_str(), data.c_str()) != 0)
  {
    const std::string why = std::strerror(errno);
    removeTemporaries();
    Fail("cannot rename " + temporaryData + " to " + data + " (" + why + ")");
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
  {
    const std::string why = std::strerror(errno);
    std::remove(temporary.c_str());
    std::remove(data.c_str());
    Fail("cannot rename " + temporary + " to " + path + " (" + why + ")");
  }
  // The previous pair's data file, when it was one of the two names and is not the new one.
  if ((previousData == first || previousData == second) && previousData != dataName)
  {
    std::remove((FolderOf(path) + previousData).c_str());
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
