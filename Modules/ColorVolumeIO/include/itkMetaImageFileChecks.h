/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkMetaImageFileChecks_h
#define itkMetaImageFileChecks_h

#include "itkImageFileCheckCommon.h"
#include "itkImageIOBase.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace itk
{
/** \class MetaImageFileChecks
 * \brief The checks of a MetaImage header (.mha/.mhd) before ITK 5.2's MetaIO reads it, which
 * MetaIO itself does not make: it reads keys of 255 characters and more into a fixed buffer, casts
 * NDims beyond int to every array length, loops for ever on some file-series patterns, and only
 * prints a warning for pixel data shorter than the header says (a partly filled image). Each
 * refuses the file with one line (ImageFileCheckCommon::Fail); ImageFileChecks::ReadHeader runs
 * them before MetaIO sees the file.
 * \ingroup ColorVolumeIO
 */
class MetaImageFileChecks : public ImageFileCheckCommon
{
public:
  /** Whether \a pattern has exactly one conversion, an integer one (d, i, u; flags 0-+ # and a
   * width of at most 2 digits allowed), and otherwise only %% for a percent sign. */
  static bool
  IsOneIntegerConversion(const std::string & pattern)
  {
    int conversions = 0;
    for (size_t i = 0; i < pattern.size(); ++i)
    {
      if (pattern[i] != '%')
      {
        continue;
      }
      if (i + 1 < pattern.size() && pattern[i + 1] == '%')
      {
        ++i;
        continue;
      }
      size_t j = i + 1;
      while (j < pattern.size() && std::string("0-+ #").find(pattern[j]) != std::string::npos)
      {
        ++j;
      }
      const size_t digits = j;
      while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && j - digits < 2)
      {
        ++j;
      }
      if (j >= pattern.size() || std::string("diu").find(pattern[j]) == std::string::npos)
      {
        return false;
      }
      ++conversions;
      i = j;
    }
    return conversions == 1;
  }

  static bool
  IsTrue(const std::string & value)
  {
    return value == "True" || value == "true" || value == "1";
  }

  /** One line of a MetaImage header as MetaIO 5.2's MET_Read reads it: leading white space
   * skipped, the key up to the first '=' or ':' (or the line's end) with trailing blanks cut,
   * the value after the separators and blanks. */
  struct MetaImageLine
  {
    int number = 0;         // 1-based
    size_t length = 0;      // characters, without the newline
    bool separated = false; // the key ends at '=' or ':', not at '\r' or the line's end
    std::string key;
    std::string value; // trailing '\r' cut, trailing blanks kept
  };

  /** The non-blank lines of the MetaImage header \a path (.mha/.mhd; empty for other files) up to
   * the one whose key is ElementDataFile (where MetaIO stops; the pixels may follow); \a
   * headerBytes, when given, receives the header's length up to and with that line. */
  static std::vector<MetaImageLine>
  MetaImageLines(const std::string & path, long long * headerBytes = nullptr)
  {
    std::vector<MetaImageLine> lines;
    const auto dot = path.find_last_of('.');
    const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
    if (ext != ".mha" && ext != ".mhd")
    {
      return lines;
    }
    std::ifstream header(path, std::ios::binary);
    long long bytes = 0;
    for (int number = 1; header; ++number)
    {
      // One line, read no further than 1001 characters: a longer one is refused, and a file
      // that is no header at all must not be read whole.
      std::string text;
      int c = 0;
      while ((c = header.get()) != std::char_traits<char>::eof() && c != '\n' && text.size() <= 1000)
      {
        text.push_back(static_cast<char>(c));
      }
      if (c == std::char_traits<char>::eof() && text.empty())
      {
        break;
      }
      bytes += static_cast<long long>(text.size()) + 1;
      size_t start = 0;
      while (start < text.size() && std::isspace(static_cast<unsigned char>(text[start])))
      {
        ++start;
      }
      if (start == text.size())
      {
        continue; // MetaIO skips white space, newlines included, before a key
      }
      MetaImageLine line;
      line.number = number;
      line.length = text.size();
      const size_t end = std::min(text.find_first_of("=:\r", start), text.size());
      line.separated = end < text.size() && text[end] != '\r';
      line.key = text.substr(start, end - start);
      line.key.erase(line.key.find_last_not_of(" \t") + 1);
      if (line.separated)
      {
        const size_t value = std::min(text.find_first_not_of("=: \t", end), text.size());
        line.value = text.substr(value);
        line.value.erase(line.value.find_last_not_of('\r') + 1);
      }
      lines.push_back(line);
      if (line.key == "ElementDataFile" || line.length > 1000)
      {
        break;
      }
    }
    if (headerBytes)
    {
      *headerBytes = bytes;
    }
    return lines;
  }

  /** The key = value lines of the MetaImage header \a path (.mha/.mhd; empty for other files), up
   * to ElementDataFile, the last (MetaImageLines, value's trailing blanks cut); \a headerBytes,
   * when given, receives the header's length, and \a rawDataFile ElementDataFile's value as MetaIO
   * reads it (trailing blanks kept). */
  static std::vector<std::pair<std::string, std::string>>
  MetaImageHeader(const std::string & path, long long * headerBytes = nullptr, std::string * rawDataFile = nullptr)
  {
    std::vector<std::pair<std::string, std::string>> fields;
    for (const MetaImageLine & line : MetaImageLines(path, headerBytes))
    {
      if (!line.separated)
      {
        continue;
      }
      if (line.key == "ElementDataFile" && rawDataFile)
      {
        *rawDataFile = line.value;
      }
      std::string value = line.value;
      value.erase(value.find_last_not_of(" \t") + 1);
      fields.emplace_back(line.key, value);
    }
    return fields;
  }

  /** Throws when a header line of the MetaImage \a path (.mha/.mhd; other files pass), up to
   * ElementDataFile, is one MetaIO 5.2 mishandles: it copies each key into 255 bytes unchecked
   * (strcpy; colorvolOptionsFuzzer found it), so a key of 255 characters or more is refused, and
   * so is a line of over 1000 (MetaIO reads 500), a line whose key ends without '=' or ':' (MetaIO
   * then reads on to the next separator, lines later, so that the lines between, an
   * ElementDataFile among them, are no keys to it and the next key is one this check never saw)
   * and an NDims that is not a number from 1 to 16. */
  static void
  CheckMetaImageHeaderLines(const std::string & path)
  {
    for (const MetaImageLine & line : MetaImageLines(path))
    {
      const std::string where = "cannot read '" + path + "': its header line " + std::to_string(line.number);
      if (line.key.size() >= 255)
      {
        Fail(where + " has a key of " + std::to_string(line.key.size()) +
             " characters, more than MetaIO reads safely (254)");
      }
      if (line.length > 1000)
      {
        Fail(where + " has more than 1000 characters, more than MetaIO reads safely");
      }
      if (!line.separated)
      {
        Fail(where + " has a key without '=' (MetaIO would read the lines after it as its value)");
      }
      if (line.key == "NDims")
      {
        // MetaIO reads it as a double and casts it to int for the length of every array that
        // depends on it (DimSize, ElementSpacing, the matrices): beyond int the cast is undefined
        // and the read loops for ever (colorvolOptionsFuzzer's input).
        const double dims = std::strtod(line.value.c_str(), nullptr);
        if (!(dims >= 1.0 && dims < 17.0))
        {
          std::string shown = line.value.substr(0, 40);
          std::replace_if(
            shown.begin(), shown.end(), [](char c) { return !std::isprint(static_cast<unsigned char>(c)); }, '?');
          Fail(where + ": NDims '" + shown + "' is not a number of dimensions from 1 to 16");
        }
      }
    }
  }

  /** Throws when the MetaImage \a path (.mha/.mhd; other files pass) has a DimSize that is not a
   * list of sizes >= 1, a file-series ElementDataFile that MetaIO cannot read safely
   * (CheckSeriesPattern), a missing data file, or less pixel data than \a io's header says. */
  static void
  CheckMetaImageComplete(const std::string & path, const ImageIOBase * io);

  /** Throws unless the file-series ElementDataFile \a raw of \a path ("name%03d.raw [min max step
   * [file dimension]]", as MetaIO reads it) is one MetaIO 5.2 reads safely: it formats the pattern
   * with an int (anything but one integer conversion is a format-string attack), copies each
   * space-separated word into 80 bytes unchecked and miscounts words at doubled or trailing
   * spaces (heap overflows), and loops from min to max by step (0: forever) reading a slice of
   * \a dims into the image per file (more files than slices: an overflow). */
  static void
  CheckSeriesPattern(const std::string & path, const std::string & raw, const std::vector<long long> & dims);
};

inline void
MetaImageFileChecks::CheckSeriesPattern(const std::string & path,
                                        const std::string & raw,
                                        const std::vector<long long> & dims)
{
  const std::string where = "cannot read '" + path + "': its ElementDataFile '" + raw + "' ";
  std::vector<std::string> words;
  for (size_t from = 0;;)
  {
    const size_t space = raw.find(' ', from);
    words.push_back(raw.substr(from, space == std::string::npos ? std::string::npos : space - from));
    if (words.back().empty() || words.back().size() >= 80)
    {
      Fail(where + "is not a file-series pattern MetaIO reads: words of 1 to 79 characters, one space apart");
    }
    if (space == std::string::npos)
    {
      break;
    }
    from = space + 1;
  }
  if (!IsOneIntegerConversion(words[0]))
  {
    Fail(where + "is not a printf pattern with one integer conversion such as %03d");
  }
  // MetaIO's reading of the rest: files min ... max by step, each one slice of the last dimension
  // (or less, by a file dimension: one slice per file bounds what every version reads).
  const long long last = dims.empty() ? 0 : dims.back();
  long long n[4] = { 0, 0, 0, 0 };
  if (words.size() > 5)
  {
    Fail(where + "has more than min, max, step and the file dimension after its pattern");
  }
  for (size_t k = 1; k < words.size(); ++k)
  {
    const std::string & w = words[k];
    const size_t sign = w[0] == '-' ? 1 : 0;
    if (w.size() == sign || w.size() > sign + 9 || w.find_first_not_of("0123456789", sign) != std::string::npos)
    {
      Fail(where + "has '" + w + "' where MetaIO reads an integer of at most 9 digits");
    }
    n[k - 1] = std::atoll(w.c_str());
  }
  const long long min = words.size() >= 2 ? n[0] : 1;
  const long long max = words.size() >= 3 ? n[1] : min + last - 1;
  const long long step = words.size() >= 4 ? n[2] : (words.size() == 3 && last > 0 ? (max - min) / last : 1);
  const long long files = last;
  const long long count = step > 0 && max >= min ? (max - min) / step + 1 : (max < min ? 0 : -1);
  if (count < 1 || count > files)
  {
    Fail(where + (count < 0 ? "steps by " + std::to_string(step) + " from " + std::to_string(min) + " to " +
                                std::to_string(max) + ", which MetaIO never finishes"
                            : "names " + std::to_string(count) + " files where the image is read from " +
                                std::to_string(files)));
  }
}

inline void
MetaImageFileChecks::CheckMetaImageComplete(const std::string & path, const ImageIOBase * io)
{
  std::string dataFile, rawDataFile;
  bool compressed = false;
  long long compressedSize = -1, headerBytes = 0;
  std::vector<long long> dims;
  for (const auto & field : MetaImageHeader(path, &headerBytes, &rawDataFile))
  {
    const std::string & key = field.first;
    const std::string & value = field.second;
    if (key == "DimSize")
    {
      std::istringstream tokens(value);
      std::string t;
      while (tokens >> t)
      {
        if (t.find_first_not_of("0123456789") != std::string::npos || std::atoll(t.c_str()) <= 0)
        {
          Fail("cannot read '" + path + "': DimSize '" + value + "' is not a list of sizes >= 1");
        }
        dims.push_back(std::atoll(t.c_str()));
      }
    }
    compressedSize = key == "CompressedDataSize" ? std::atoll(value.c_str()) : compressedSize;
    compressed = key == "CompressedData" ? IsTrue(value) : compressed;
    dataFile = key == "ElementDataFile" ? value : dataFile;
  }
  if (dataFile.find('%') != std::string::npos && dataFile != "LIST")
  {
    CheckSeriesPattern(path, rawDataFile, dims);
  }
  if (dataFile.empty() || (compressed && compressedSize < 0))
  {
    return; // nothing to check against
  }
  long long available = -1;
  if (dataFile == "LOCAL")
  {
    available = FileSize(path) - headerBytes;
  }
  else if (dataFile.find_first_of("%") == std::string::npos && dataFile != "LIST")
  {
    const std::string folder = path.find('/') == std::string::npos ? "." : path.substr(0, path.find_last_of('/'));
    available = FileSize(dataFile[0] == '/' ? dataFile : folder + "/" + dataFile);
    if (available < 0)
    {
      Fail("cannot read '" + path + "': its data file '" + dataFile + "' does not exist");
    }
  }
  else
  {
    return;
  }
  if (compressed && double(io->GetImageSizeInBytes()) > ZlibMaximumRatio * double(std::max(compressedSize, 1LL)))
  {
    Fail("cannot read '" + path + "': its " + std::to_string(io->GetImageSizeInBytes()) +
         " bytes of pixels cannot come from " + std::to_string(compressedSize) +
         " bytes of compressed data (zlib inflates at most 1032:1)");
  }
  const long long expected = compressed ? compressedSize : static_cast<long long>(io->GetImageSizeInBytes());
  if (available < expected)
  {
    Fail("cannot read '" + path + "': truncated, " + std::to_string(std::max(available, 0LL)) + " of " +
         std::to_string(expected) + " bytes of " + (compressed ? "compressed " : "") + "pixel data");
  }
}
} // end namespace itk

#endif
