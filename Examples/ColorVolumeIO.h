/*=========================================================================
 *
 *  ColorVol: writing outputs so that nothing is lost, shared by the programs.
 *
 *=========================================================================*/
#ifndef ColorVolumeIO_h
#define ColorVolumeIO_h

#include "itkImageFileWriter.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

namespace ColorVolumeIO
{
/** Writes \a image to a temporary name in the destination folder (keeping the extension, which
 * picks the format), then renames it into place: a failure or a kill never leaves a partial file
 * nor destroys the previous one. */
template <typename TImage>
void
WriteAtomically(const TImage * image, const std::string & path, bool compress = true)
{
  const std::string::size_type dot = path.find_last_of('.');
  const std::string temporary =
    dot == std::string::npos ? path + ".partial" : path.substr(0, dot) + ".partial" + path.substr(dot);
  auto writer = itk::ImageFileWriter<TImage>::New();
  writer->SetInput(image);
  writer->SetFileName(temporary);
  writer->SetUseCompression(compress);
  try
  {
    writer->Update();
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
