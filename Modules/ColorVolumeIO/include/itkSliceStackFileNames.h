/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSliceStackFileNames_h
#define itkSliceStackFileNames_h

#include "itkMacro.h"
#include "itkNumericSeriesFileNames.h"
#include "itkObject.h"
#include "itkObjectFactory.h"
#include "itksys/Directory.hxx"

#include <algorithm>
#include <cctype>
#include <glob.h>
#include <string>
#include <sys/stat.h>
#include <vector>

namespace itk
{
/** \class SliceStackFileNames
 * \brief The slice files of a photographic stack, in numeric order: every image file of a
 * folder, the files a glob matches ('slices/*.png'), or the files a printf pattern names
 * ('vm%04d.png', one integer conversion), optionally only slice numbers First ... Last.
 *
 * A slice's number is the last run of digits in its file name (SliceNumber); files sort by it,
 * then by name, so 'a9.png' comes before 'a10.png'. Folders list the files whose extension is an
 * image format's (IsSliceFile: PNG, JPEG, TIFF, BMP, EXR, PNM, TGA), ignoring case. A printf
 * pattern takes the numbers of the slice range (default 0 ... 99999) through ITK's
 * NumericSeriesFileNames and keeps the names of regular files; a pattern with anything but one
 * integer conversion (and %% for a percent sign) throws, since a format string is never passed
 * on unchecked.
 *
 * \ingroup ColorVolumeIO
 */
class SliceStackFileNames : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SliceStackFileNames);

  using Self = SliceStackFileNames;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(SliceStackFileNames, Object);

  /** A folder, a glob or a printf pattern. */
  itkSetStringMacro(Pattern);
  itkGetStringMacro(Pattern);

  /** Only slices numbered \a first ... \a last. */
  void
  SetSliceRange(long first, long last)
  {
    m_First = first;
    m_Last = last;
    m_UseSliceRange = true;
    this->Modified();
  }
  void
  RemoveSliceRange()
  {
    m_UseSliceRange = false;
    this->Modified();
  }
  itkGetConstMacro(UseSliceRange, bool);

  /** The slice files, in numeric order (empty when nothing matches). */
  std::vector<std::string>
  GetFileNames() const
  {
    std::vector<std::string> files;
    if (IsDirectory(m_Pattern))
    {
      files = FolderFiles(m_Pattern);
    }
    else if (m_Pattern.find_first_of("*?[") != std::string::npos)
    {
      files = GlobFiles(m_Pattern);
    }
    else if (m_Pattern.find('%') != std::string::npos)
    {
      files = this->PatternFiles();
    }
    std::sort(files.begin(), files.end(), [](const std::string & a, const std::string & b) {
      const long na = SliceNumber(a), nb = SliceNumber(b);
      return na != nb ? na < nb : a < b;
    });
    if (m_UseSliceRange)
    {
      files.erase(std::remove_if(files.begin(),
                                 files.end(),
                                 [this](const std::string & f) {
                                   const long n = SliceNumber(f);
                                   return n < m_First || n > m_Last;
                                 }),
                  files.end());
    }
    return files;
  }

  /** The pattern with its one integer conversion (flags and width allowed) as an unsigned long's,
   * which NumericSeriesFileNames passes; throws when it has none, several or another kind. */
  std::string
  SeriesFormat() const
  {
    std::string format;
    int conversions = 0;
    for (size_t i = 0; i < m_Pattern.size(); ++i)
    {
      format += m_Pattern[i];
      if (m_Pattern[i] != '%')
      {
        continue;
      }
      if (i + 1 < m_Pattern.size() && m_Pattern[i + 1] == '%')
      {
        format += m_Pattern[++i];
        continue;
      }
      size_t j = i + 1;
      while (j < m_Pattern.size() && std::string("0-+ #").find(m_Pattern[j]) != std::string::npos)
      {
        format += m_Pattern[j++];
      }
      while (j < m_Pattern.size() && std::isdigit(static_cast<unsigned char>(m_Pattern[j])) && j - i < 6)
      {
        format += m_Pattern[j++];
      }
      if (j >= m_Pattern.size() || std::string("diu").find(m_Pattern[j]) == std::string::npos)
      {
        itkExceptionMacro(<< "the slice pattern '" << m_Pattern
                          << "' is not a printf pattern with one integer conversion such as %04d");
      }
      format += "lu";
      ++conversions;
      i = j;
    }
    if (conversions != 1)
    {
      itkExceptionMacro(<< "the slice pattern '" << m_Pattern << "' has " << conversions
                        << " integer conversions; it needs one, such as %04d");
    }
    return format;
  }

  /** Whether \a path names a stack (a folder, a glob or a printf pattern) rather than one file. */
  static bool
  IsStack(const std::string & path)
  {
    return IsDirectory(path) || path.find_first_of("*?[%") != std::string::npos;
  }

  /** The last run of digits in a file name (its slice number), or -1. */
  static long
  SliceNumber(const std::string & path)
  {
    const std::string name = path.substr(path.find_last_of('/') + 1);
    long number = -1;
    for (size_t i = 0; i < name.size();)
    {
      if (std::isdigit(static_cast<unsigned char>(name[i])))
      {
        size_t j = i;
        while (j < name.size() && std::isdigit(static_cast<unsigned char>(name[j])))
        {
          ++j;
        }
        number = std::stol(name.substr(i, std::min<size_t>(j - i, 15)));
        i = j;
      }
      else
      {
        ++i;
      }
    }
    return number;
  }

  /** Whether \a name ends in an image format's extension (any case). */
  static bool
  IsSliceFile(const std::string & name)
  {
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    for (const char * e : { ".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp", ".exr", ".ppm", ".pgm", ".pnm", ".tga" })
    {
      const std::string ext = e;
      if (lower.size() > ext.size() && lower.compare(lower.size() - ext.size(), ext.size(), ext) == 0)
      {
        return true;
      }
    }
    return false;
  }

protected:
  SliceStackFileNames() = default;
  ~SliceStackFileNames() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "Pattern: " << m_Pattern << std::endl;
    os << indent << "SliceRange: " << (m_UseSliceRange ? "" : "(unused) ") << m_First << " - " << m_Last << std::endl;
  }

private:
  static bool
  IsDirectory(const std::string & path)
  {
    struct stat st;
    return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
  }

  static bool
  IsFile(const std::string & path)
  {
    struct stat st;
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
  }

  static std::vector<std::string>
  FolderFiles(const std::string & folder)
  {
    std::vector<std::string> files;
    itksys::Directory directory;
    if (directory.Load(folder))
    {
      for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
      {
        const std::string name = directory.GetFile(i);
        if (IsSliceFile(name))
        {
          files.push_back(folder + "/" + name);
        }
      }
    }
    return files;
  }

  static std::vector<std::string>
  GlobFiles(const std::string & pattern)
  {
    std::vector<std::string> files;
    glob_t g;
    if (::glob(pattern.c_str(), 0, nullptr, &g) == 0)
    {
      for (size_t i = 0; i < g.gl_pathc; ++i)
      {
        files.push_back(g.gl_pathv[i]);
      }
    }
    ::globfree(&g);
    return files;
  }

  std::vector<std::string>
  PatternFiles() const
  {
    auto names = NumericSeriesFileNames::New();
    names->SetSeriesFormat(this->SeriesFormat());
    names->SetStartIndex(SizeValueType(std::max(m_UseSliceRange ? m_First : 0L, 0L)));
    names->SetEndIndex(SizeValueType(std::max(m_UseSliceRange ? m_Last : 99999L, 0L)));
    names->SetIncrementIndex(1);
    std::vector<std::string> files;
    if (m_UseSliceRange && m_Last < 0)
    {
      return files;
    }
    for (const std::string & name : names->GetFileNames())
    {
      if (IsFile(name))
      {
        files.push_back(name);
      }
    }
    return files;
  }

  std::string m_Pattern;
  long m_First{ 0 };
  long m_Last{ 0 };
  bool m_UseSliceRange{ false };
};
} // end namespace itk

#endif
