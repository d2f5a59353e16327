/*=========================================================================
 *
 *  ColorVol: writing outputs so that nothing is lost, shared by the programs.
 *
 *=========================================================================*/
#ifndef ColorVolumeIO_h
#define ColorVolumeIO_h

#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"

#include <cctype>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace ColorVolumeIO
{
/** Writes \a image to a temporary name in the destination folder (keeping the extension, which
 * picks the format), reads it back and checks it, then renames it into place: a failure or a kill
 * never leaves a partial file nor destroys the previous one. The check is needed because some ITK
 * 5.2 writers do not report a write that fails part-way (disk full, file-size limit): MetaIO then
 * leaves a short file and reports success. Lossless formats must read back bit-identical; lossy
 * ones (JPEG) must read back at the same size. */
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

  try
  {
    writer->Update();
    auto reader = itk::ImageFileReader<TImage>::New();
    reader->SetFileName(temporary);
    reader->Update();
    const TImage * back = reader->GetOutput();
    const auto region = image->GetBufferedRegion();
    const bool lossy = ext == ".jpg" || ext == ".jpeg";
    bool complete = back->GetLargestPossibleRegion().GetSize() == region.GetSize();
    if (complete && !lossy && image->GetBufferedRegion() == image->GetLargestPossibleRegion())
    {
      complete = std::memcmp(back->GetBufferPointer(),
                             image->GetBufferPointer(),
                             region.GetNumberOfPixels() * sizeof(typename TImage::PixelType)) == 0;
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
