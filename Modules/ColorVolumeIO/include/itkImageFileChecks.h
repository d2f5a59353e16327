/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkImageFileChecks_h
#define itkImageFileChecks_h

#include "itkImageIOBase.h"
#include "itkMetaImageFileChecks.h"
#include "itkImageIOFactory.h"
#include "itkNumericTraits.h"
#include "itkObjectFactoryBase.h"
#include "itkEightBitImageIO.h"
#include "itkOpenImageIOImageIO.h"
#include "itkQuietStandardError.h"
#include "itkStreamingNrrdImageIO.h"

#include <algorithm>
#include <cstdint>
#include <cctype>
#include <cstdlib>
#include <type_traits>
#include <cstring>
#include <fstream>
#include <vector>
#include <utility>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace itk
{
/** \class ImageFileChecks
 * \brief The checks a file passes before it is read, so that a bad file is one clear error
 * (an ExceptionObject whose description names the file and the cause) instead of a crash, a
 * partly filled image or a runaway allocation.
 *
 * - ReadHeader: the file is not empty, readable, in a format ITK or OpenImageIO recognises (by
 *   content), its header reads and claims a voxel count whose byte size neither overflows 64 bits
 *   nor exceeds 1 PiB, nor the voxel budget, and a MetaImage's pixel data is complete.
 * - The MetaImage checks (MetaImageFileChecks, inherited): the header lines as MetaIO reads them,
 *   file-series patterns, and pixel data as long as the header says.
 * - CheckVoxelBudget: with the environment variable COLORVOL_MAX_VOXELS=N set, a volume (read or
 *   made) or rendering of more than N voxels is refused (shared machines, fuzzers).
 * - CreateReadIO / PreferOpenImageIOForPNGAndJPEG: ITK 5.2's PNG reader aborts the process on a
 *   corrupt file (libpng's error without a recovery point), its JPEG IO crashes in jpeg_destroy on
 *   one (already while the factory probes the file) and its TIFF IO overflows a heap buffer
 *   copying a corrupt file's tags; so PNG, JPEG and TIFF (multi-page TIFF volumes too, as
 *   OpenImageIOImageIO's pages) are read through OpenImageIO, which reports such files.
 *
 * \ingroup ColorVolumeIO
 */
class ImageFileChecks : public MetaImageFileChecks
{
public:
  /** Registers OpenImageIO's factory and unregisters ITK's PNG and JPEG factories (process-wide;
   * ImageFileReader and ImageFileWriter then read and write those formats through OpenImageIO). */
  static void
  PreferOpenImageIOForPNGAndJPEG()
  {
    OpenImageIOImageIOFactory::RegisterOneFactory();
    for (auto * f : ObjectFactoryBase::GetRegisteredFactories())
    {
      const std::string name = f->GetNameOfClass();
      if (name == "PNGImageIOFactory" || name == "JPEGImageIOFactory")
      {
        ObjectFactoryBase::UnRegisterFactory(f);
      }
    }
  }

  /** The IO that reads \a path, chosen by content (ITK's factory; TIFF through OpenImageIO), or
   * null when no IO recognises it. */
  static ImageIOBase::Pointer
  CreateReadIO(const std::string & path)
  {
    const QuietStandardError quiet; // libtiff and friends print while probing
    ImageIOBase::Pointer io = ImageIOFactory::CreateImageIO(path.c_str(), ImageIOFactory::IOFileModeEnum::ReadMode);
    if (io && std::strcmp(io->GetNameOfClass(), "TIFFImageIO") == 0)
    {
      return OpenImageIOImageIO::New().GetPointer();
    }
    if (io && std::strcmp(io->GetNameOfClass(), "NrrdImageIO") == 0)
    {
      return StreamingNrrdImageIO::New().GetPointer(); // NrrdImageIO, streaming raw data
    }
    return io;
  }

  /** CreateReadIO's IO behind an EightBitImageIO, for an 8-bit output: components scaled from
   * the file's range (16-bit, float), not cast. */
  static ImageIOBase::Pointer
  CreateEightBitReadIO(const std::string & path)
  {
    ImageIOBase::Pointer inner = CreateReadIO(path);
    if (!inner)
    {
      return nullptr;
    }
    auto io = EightBitImageIO::New();
    io->SetInnerIO(inner);
    return io.GetPointer();
  }

  /** The IO an image of \a TImage reads \a path with: CreateEightBitReadIO for 8-bit unsigned
   * components, else CreateReadIO. */
  template <typename TImage>
  static ImageIOBase::Pointer
  CreateReadIOFor(const std::string & path)
  {
    using Component = typename NumericTraits<typename TImage::PixelType>::ValueType;
    return std::is_same<Component, unsigned char>::value ? CreateEightBitReadIO(path) : CreateReadIO(path);
  }

  /** The header of one image file, every check above passed. */
  static ImageIOBase::Pointer
  ReadHeader(const std::string & path)
  {
    if (FileSize(path) == 0)
    {
      Fail("cannot read '" + path + "': the file is empty");
    }
    if (::access(path.c_str(), R_OK) != 0)
    {
      Fail("cannot read '" + path + "': permission denied");
    }
    return ReadHeader(path, CreateReadIO(path));
  }

  /** ReadHeader through the given \a io (null: the format is not recognised). */
  static ImageIOBase::Pointer
  ReadHeader(const std::string & path, ImageIOBase::Pointer io)
  {
    if (!io)
    {
      Fail("cannot read '" + path + "': not an image format ITK or OpenImageIO recognises");
    }
    io->SetFileName(path);
    CheckMetaImageHeaderLines(path);
    try
    {
      const QuietStandardError quiet; // libpng and libtiff print their own diagnostics
      io->ReadImageInformation();
    }
    catch (const ExceptionObject & e)
    {
      Fail("cannot read '" + path + "': " + OneLine(e));
    }
    CheckHeaderSize(path, io);
    CheckVoxelBudget(double(VoxelCount(io)), "'" + path + "'");
    CheckMetaImageComplete(path, io);
    CheckInflatedSize(path, io);
    return io;
  }

  /** Throws when \a count exceeds COLORVOL_MAX_VOXELS (when set), naming \a what. */
  static void
  CheckVoxelBudget(double count, const std::string & what)
  {
    const char * cap = std::getenv("COLORVOL_MAX_VOXELS");
    if (cap && *cap && count > std::atof(cap))
    {
      Fail(what + " has " + std::to_string(static_cast<long long>(count)) +
           " voxels, more than COLORVOL_MAX_VOXELS=" + cap);
    }
  }

  /** Whether ITK's reader can read any region of \a path without the rest: an uncompressed
   * MetaImage (.mha/.mhd) whose pixels lie in one file (LOCAL or one named data file), which
   * MetaImageIO reads row by row, or a raw NRRD (.nrrd/.nhdr) in one file, which
   * StreamingNrrdImageIO reads so. A compressed one must be inflated from its start, and the
   * other formats are read whole. */
  static bool
  ReadsRegions(const std::string & path)
  {
    const auto dot = path.find_last_of('.');
    const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
    if (ext == ".nrrd" || ext == ".nhdr")
    {
      return StreamingNrrdImageIO::IsStreamable(path);
    }
    const std::vector<std::pair<std::string, std::string>> fields = MetaImageHeader(path);
    bool compressed = false;
    for (const auto & field : fields)
    {
      compressed = field.first == "CompressedData" ? IsTrue(field.second) : compressed;
      if (field.first == "ElementDataFile")
      {
        return !compressed && field.second != "LIST" && field.second.find('%') == std::string::npos;
      }
    }
    return false;
  }

private:
  static std::uint64_t
  VoxelCount(const ImageIOBase * io)
  {
    std::uint64_t voxels = 1;
    for (unsigned int d = 0; d < io->GetNumberOfDimensions(); ++d)
    {
      voxels *= io->GetDimensions(d);
    }
    return voxels;
  }

  /** zlib (deflate) inflates at most 1032:1: a PNG whose declared pixels need more bytes than
   * that times the file's size cannot hold them (a truncated or hostile file), and is refused
   * before anything is allocated. */
  static void
  CheckInflatedSize(const std::string & path, const ImageIOBase * io)
  {
    const auto dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : path.substr(dot);
    for (char & c : ext)
    {
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    if (ext != ".png")
    {
      return;
    }
    const long long fileBytes = FileSize(path);
    // The rows' filter bytes are part of what is compressed.
    const double declared =
      double(io->GetImageSizeInBytes()) + double(io->GetNumberOfDimensions() > 1 ? io->GetDimensions(1) : 1);
    if (fileBytes > 0 && declared > ZlibMaximumRatio * double(fileBytes))
    {
      Fail("cannot read '" + path + "': it declares " + std::to_string(io->GetDimensions(0)) + "x" +
           std::to_string(io->GetNumberOfDimensions() > 1 ? io->GetDimensions(1) : 1) + " pixels (" +
           std::to_string(static_cast<long long>(declared)) + " bytes), more than its " + std::to_string(fileBytes) +
           " bytes can hold (zlib inflates at most 1032:1): truncated or corrupt");
    }
  }

  /** A header may claim more voxels than any byte count holds (a corrupt or hostile file). */
  static void
  CheckHeaderSize(const std::string & path, const ImageIOBase * io)
  {
    std::uint64_t bytes = io->GetComponentSize() * io->GetNumberOfComponents();
    std::string size;
    for (unsigned int d = 0; d < io->GetNumberOfDimensions(); ++d)
    {
      size += (d ? "x" : "") + std::to_string(io->GetDimensions(d));
      if (io->GetDimensions(d) == 0 || __builtin_mul_overflow(bytes, std::uint64_t{ io->GetDimensions(d) }, &bytes))
      {
        bytes = 0;
        break;
      }
    }
    if (bytes == 0 || bytes > (std::uint64_t{ 1 } << 50))
    {
      Fail("cannot read '" + path + "': its header claims " + size + " voxels of " +
           std::to_string(io->GetNumberOfComponents()) + " components, " +
           (bytes == 0 ? "an empty or overflowing (over 2^64) byte count" : "more than 1 PiB"));
    }
  }
};

} // end namespace itk

#endif
