/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkStreamingNrrdImageIO_h
#define itkStreamingNrrdImageIO_h

#include "itkByteSwapper.h"
#include "itkNrrdImageIO.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace itk
{
/** \class StreamingNrrdImageIO
 * \brief ITK's NrrdImageIO, reading any region of a raw-encoded NRRD without the rest.
 *
 * ITK 5.2's NrrdImageIO reads a whole file for any requested region (CanStreamRead is false), so
 * a consumer that pulls a large volume brick by brick (a bricked ray caster) would read all of it
 * for every brick. For a NRRD whose data is raw (`encoding: raw`), in one file (attached after the
 * header, or one detached `data file`), without `line skip` or a non-zero `byte skip`, this IO
 * streams: it reads the rows of the IO region from the file at their offsets and swaps bytes when
 * the file's `endian` is not the machine's. Every other NRRD (gzip, bzip2, ascii, hex, a list of
 * data files) is read by NrrdImageIO as before. The header itself is always NrrdImageIO's (the
 * geometry, the pixel type, the metadata). IsStreamable(path) says which files stream.
 *
 * \ingroup ColorVolumeIO
 */
class StreamingNrrdImageIO : public NrrdImageIO
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(StreamingNrrdImageIO);

  using Self = StreamingNrrdImageIO;
  using Superclass = NrrdImageIO;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(StreamingNrrdImageIO, NrrdImageIO);

  /** Where a raw NRRD's data lies: its file and the offset of its first byte. */
  struct RawData
  {
    bool streamable{ false };
    std::string file;
    long long offset{ 0 };
    bool bigEndian{ false };
    std::vector<unsigned long long> sizes; // the header's sizes, fastest axis first
  };

  /** The raw data of the NRRD \a path (streamable false when it is not raw in one file). */
  static RawData
  FindRawData(const std::string & path)
  {
    RawData raw;
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
      return raw;
    }
    std::string line;
    if (!std::getline(in, line) || line.compare(0, 4, "NRRD") != 0)
    {
      return raw;
    }
    std::string encoding, endian, dataFile;
    bool unsupported = false;
    long long offset = static_cast<long long>(line.size()) + 1;
    while (std::getline(in, line))
    {
      offset += static_cast<long long>(line.size()) + 1;
      if (line.empty() || line == "\r")
      {
        break; // the end of the header; attached data follows
      }
      if (line[0] == '#')
      {
        continue;
      }
      const auto colon = line.find(':');
      if (colon == std::string::npos || line.compare(colon, 3, ":=") == 0)
      {
        continue; // key/value pairs (key:=value) carry no layout
      }
      const std::string field = line.substr(0, colon);
      std::string value = line.substr(colon + 1);
      value.erase(0, value.find_first_not_of(" \t"));
      while (!value.empty() && (value.back() == '\r' || value.back() == ' '))
      {
        value.pop_back();
      }
      if (field == "encoding")
      {
        encoding = value;
      }
      else if (field == "endian")
      {
        endian = value;
      }
      else if (field == "sizes")
      {
        std::istringstream values(value);
        unsigned long long v = 0;
        while (values >> v)
        {
          raw.sizes.push_back(v);
        }
      }
      else if (field == "kinds")
      {
        // A range axis (the components: RGB-color, vector, ...) anywhere but first is permuted
        // by NrrdImageIO, so the file's rows are not the image's.
        std::istringstream values(value);
        std::string kind;
        for (int axis = 0; values >> kind; ++axis)
        {
          const bool domain = kind == "domain" || kind == "space" || kind == "time" || kind == "???" || kind == "none";
          unsupported = unsupported || (axis > 0 && !domain);
        }
      }
      else if (field == "data file" || field == "datafile")
      {
        dataFile = value;
      }
      else if (field == "line skip" || field == "lineskip" ||
               ((field == "byte skip" || field == "byteskip") && value != "0"))
      {
        unsupported = true;
      }
    }
    if (!in && !in.eof())
    {
      return raw;
    }
    if (encoding != "raw" || unsupported || dataFile == "LIST" || dataFile.find(' ') != std::string::npos ||
        dataFile.find('%') != std::string::npos)
    {
      return raw;
    }
    raw.bigEndian = endian == "big";
    if (dataFile.empty())
    {
      raw.file = path;
      raw.offset = offset;
    }
    else
    {
      const auto slash = path.find_last_of('/');
      raw.file = dataFile[0] == '/' || slash == std::string::npos ? dataFile : path.substr(0, slash + 1) + dataFile;
      raw.offset = 0;
    }
    raw.streamable = true;
    return raw;
  }

  /** Whether \a path is a NRRD this IO reads region by region. */
  static bool
  IsStreamable(const std::string & path)
  {
    return FindRawData(path).streamable;
  }

  void
  ReadImageInformation() override
  {
    Superclass::ReadImageInformation();
    m_Raw = FindRawData(this->GetFileName());
    // The rows lie where this IO reads them only when the components are the fastest axis (or
    // there is one) and the other axes are the image's, in order.
    const unsigned int n = this->GetNumberOfDimensions();
    const unsigned int c = this->GetNumberOfComponents();
    const size_t first = c > 1 ? 1 : 0;
    bool layout = m_Raw.sizes.size() == n + first && (c == 1 || m_Raw.sizes[0] == c);
    for (unsigned int k = 0; layout && k < n; ++k)
    {
      layout = m_Raw.sizes[first + k] == this->GetDimensions(k);
    }
    m_Raw.streamable = m_Raw.streamable && layout;
  }

  bool
  CanStreamRead() override
  {
    return m_Raw.streamable;
  }

  ImageIORegion
  GenerateStreamableReadRegionFromRequestedRegion(const ImageIORegion & requested) const override
  {
    const unsigned int n = this->GetNumberOfDimensions();
    ImageIORegion region(n);
    for (unsigned int k = 0; k < n; ++k)
    {
      const bool given = k < requested.GetImageDimension();
      const bool stream = m_Raw.streamable && this->GetUseStreamedReading() && given;
      region.SetIndex(k, stream ? requested.GetIndex(k) : 0);
      region.SetSize(k, stream ? requested.GetSize(k) : this->GetDimensions(k));
    }
    return region;
  }

  void
  Read(void * buffer) override
  {
    if (!m_Raw.streamable)
    {
      Superclass::Read(buffer);
      return;
    }
    const ImageIORegion region = this->GetIORegion();
    const unsigned int n = this->GetNumberOfDimensions();
    const size_t pixelBytes = this->GetComponentSize() * this->GetNumberOfComponents();
    long long wholeBytes = static_cast<long long>(pixelBytes);
    for (unsigned int k = 0; k < n; ++k)
    {
      wholeBytes *= static_cast<long long>(this->GetDimensions(k));
    }
    const int fd = ::open(m_Raw.file.c_str(), O_RDONLY);
    if (fd < 0)
    {
      itkExceptionMacro(<< "cannot open the data file " << m_Raw.file << " of " << this->GetFileName());
    }
    struct stat st;
    if (::fstat(fd, &st) != 0 || st.st_size < m_Raw.offset + wholeBytes)
    {
      ::close(fd);
      itkExceptionMacro(<< "the data of " << this->GetFileName() << " is shorter than its header says (" << wholeBytes
                        << " bytes from offset " << m_Raw.offset << " in " << m_Raw.file << ")");
    }
    // Row by row (a row: the region's extent along axis 0), in the region's order.
    const size_t rowBytes = region.GetSize(0) * pixelBytes;
    size_t rows = 1;
    for (unsigned int k = 1; k < n; ++k)
    {
      rows *= region.GetSize(k);
    }
    auto * out = static_cast<char *>(buffer);
    std::vector<IndexValueType> at(n, 0);
    for (size_t r = 0; r < rows; ++r)
    {
      long long linear = 0, stride = 1;
      for (unsigned int k = 0; k < n; ++k)
      {
        linear += (region.GetIndex(k) + (k == 0 ? 0 : at[k])) * stride;
        stride *= static_cast<long long>(this->GetDimensions(k));
      }
      const long long offset = m_Raw.offset + linear * static_cast<long long>(pixelBytes);
      size_t done = 0;
      while (done < rowBytes)
      {
        const ssize_t got = ::pread(fd, out + done, rowBytes - done, static_cast<off_t>(offset + done));
        if (got <= 0)
        {
          ::close(fd);
          itkExceptionMacro(<< "cannot read the data of " << this->GetFileName() << " at byte " << offset + done);
        }
        done += static_cast<size_t>(got);
      }
      out += rowBytes;
      for (unsigned int k = 1; k < n && ++at[k] == static_cast<IndexValueType>(region.GetSize(k)); ++k)
      {
        at[k] = 0;
      }
    }
    ::close(fd);
    SwapToMachineOrder(static_cast<char *>(buffer), rows * region.GetSize(0) * this->GetNumberOfComponents());
  }

protected:
  StreamingNrrdImageIO() = default;
  ~StreamingNrrdImageIO() override = default;

private:
  void
  SwapToMachineOrder(char * data, size_t components) const
  {
    const size_t bytes = this->GetComponentSize();
    if (m_Raw.bigEndian == ByteSwapper<int>::SystemIsBigEndian() || bytes == 1)
    {
      return;
    }
    for (size_t i = 0; i < components; ++i)
    {
      std::reverse(data + i * bytes, data + (i + 1) * bytes);
    }
  }

  RawData m_Raw;
};
} // end namespace itk

#endif
