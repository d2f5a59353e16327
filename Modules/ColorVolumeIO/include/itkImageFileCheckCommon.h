/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkImageFileCheckCommon_h
#define itkImageFileCheckCommon_h

#include "itkMacro.h"

#include <algorithm>
#include <cstring>
#include <string>
#include <sys/stat.h>

namespace itk
{
/** \class ImageFileCheckCommon
 * \brief What every check of ImageFileChecks shares: its one-line failure (an ExceptionObject
 * whose description names the file and the cause) and a file's size.
 * \ingroup ColorVolumeIO
 */
class ImageFileCheckCommon
{
public:
  /** An exception's description as one line: without ITK's "ITK ERROR: " prefix and the object's
   * address, newlines folded. */
  static std::string
  OneLine(const ExceptionObject & e)
  {
    std::string d = e.GetDescription();
    const std::string prefix = "ITK ERROR: ";
    if (d.compare(0, prefix.size(), prefix) == 0)
    {
      d.erase(0, prefix.size());
    }
    const auto open = d.find("(0x");
    const auto close = d.find("): ");
    if (open != std::string::npos && close != std::string::npos && open < close && d.find_first_of(" :", 0) >= open)
    {
      d.erase(open, close + 1 - open);
    }
    std::replace(d.begin(), d.end(), '\n', ' ');
    return d;
  }

  /** The size of a file in bytes, or -1. */
  static long long
  FileSize(const std::string & path)
  {
    struct stat st;
    return ::stat(path.c_str(), &st) == 0 ? static_cast<long long>(st.st_size) : -1;
  }

  /** Throws an ExceptionObject whose description is \a message (which names the file). */
  [[noreturn]] static void
  Fail(const std::string & message)
  {
    throw ExceptionObject(__FILE__, __LINE__, message, CheckLocation());
  }

  /** Whether \a e was thrown by Fail (its description names the file and the cause). */
  static bool
  IsCheckFailure(const ExceptionObject & e)
  {
    return std::strcmp(e.GetLocation(), CheckLocation()) == 0;
  }

protected:
  /** zlib (deflate) inflates at most 1032:1: compressed data cannot hold more bytes than that. */
  static constexpr double ZlibMaximumRatio = 1032.0;

private:
  static const char *
  CheckLocation()
  {
    return "itk::ImageFileChecks";
  }
};
} // end namespace itk

#endif
