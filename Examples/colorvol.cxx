/*=========================================================================
 *
 *  colorvol: the command-line tool. Render a photographic color volume with any of the paper's
 *  opacity transfer functions, write opacity / gradient volumes for segmentation work, or write
 *  the photographic phantom.
 *
 *  Exit codes: 0 ok, 1 failure (a file, a parameter, what was expected), 2 usage.
 *
 *=========================================================================*/
#include "ColorVolumeIO.h"
#include "ColorVolumeRendering.h"

#include "itkCommand.h"
#include "itkImageFileReader.h"
#include "itkImageIOFactory.h"
#include "itkImageSeriesReader.h"
#include "itkOpenImageIOImageIO.h"
#include "itkPhotographicPhantomImageSource.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <cerrno>
#include <fcntl.h>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <dirent.h>
#include <fstream>
#include <glob.h>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace
{
namespace R = ColorVolumeRendering;
using RGBImage = R::RGBImage;

/** A usage error: exit code 2. */
struct UsageError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};
/** A failure (file, data, parameter value): exit code 1. */
struct Failure : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

const char * const MainHelp = R"(colorvol: volume rendering of photographic color volumes (Ebert et al. 2002)

usage: colorvol COMMAND [options]

commands:
  render IN -o OUT.png     ray-cast IN with an opacity transfer function
  opacity IN -o OUT.mha    write the opacity volume (and --gradient G.mha) for segmentation work
  phantom -o OUT.mha       write the photographic phantom (and --labels L.mha)
  figures IN -o DIR        the paper's figure set on IN, with an index.html contact sheet
  rank-tf [IN --labels L]  score every transfer function by how well its opacity delineates the
                           label boundaries (default: on the phantom)
  help [COMMAND]           this text, or a command's options

IN is any volume or image ITK reads (MetaImage, NRRD, NIfTI, TIFF, PNG, JPEG, EXR, ...), a folder
of numbered slices, a glob ('slices/*.png') or a printf pattern ('vm%04d.png') of slices, stacked
in numeric order. Exit codes: 0 ok, 1 failure, 2 usage.
)";

const char * const InputHelp = R"(input options:
  --spacing SX,SY,SZ       voxel spacing in mm (overrides the file's)
  --direction DX,DY,DZ     axis signs: +1 or -1 per axis, so that physical space is LPS (the
                           Visible Human stacks: columns to the left, rows to anterior, slice
                           numbers to inferior: --direction 1,-1,-1). Default 1,1,1
  --region X,Y,W,H         in-plane sub-volume; --region center:WxH for a centred one; --region
                           auto for the box around everything that is not --background
  --slices A-B             slice numbers A to B (stacks: the numbers in the file names; volumes: z)
  --background COLOR       white, blue, none, auto (mean of the slices' borders) or R,G,B: voxels
                           within --background-tolerance dE*uv (default 12) become transparent
)";

const char * const RenderHelp = R"(usage: colorvol render IN -o OUT.png [options]

  --tf NAME                L, u, v, rgb-grad, luv-grad, rgb-dot16|17|18, luv-dot16|17|18
                           (default luv-grad)
  --scale S --exponent E   eq. 13: opacity = clamp((alpha * S)^E); default scale per --tf, E = 1
  --view V                 left, right, anterior, posterior, superior, inferior or X,Y,Z
  --up X,Y,Z               view-up (default: superior, or anterior for superior/inferior views)
  --size N | WxH           output size (default 512)
  --zoom Z                 default 1 (the whole volume fits)
  --perspective            perspective projection (default orthographic)
  --sample-distance MM     default: the smallest spacing
  --shading on|off         ambient + diffuse shading (default on)
  --shadows on|off         shadows (default off)
  --crop X0,Y0,Z0,X1,Y1,Z1 render only this index box
  --clip PX,PY,PZ,NX,NY,NZ keep the half-space the normal points into (up to 6)
  --quiet                  no progress bar
)";

const char * const OpacityHelp = R"(usage: colorvol opacity IN -o OUT.mha [options]

  --tf NAME --scale S --exponent E   as for render
  --gradient G.mha                   also write the color distance gradient (Vector<float, 3>)
)";

const char * const FiguresHelp = R"(usage: colorvol figures IN -o DIR [options]

Writes the paper's figure set into the folder DIR: on one slice (--slice, default the middle),
Fig. 1 (the photograph), Fig. 2 (L*, u*, v* opacities), Fig. 6 (RGB and L*u*v* gradient
magnitudes), Fig. 7 (those and the eq. 18 opacities composited in yellow-green over the slice) and
Fig. 8 (RGB and L*u*v* dot products, eq. 16-18); and Fig. 9-11-style renderings of the volume
(each component and gradient; u* and the dot products cut away; L*u*v* gradient side and top views
at the paper's exponents 1.2, 0.9, 0.5 and 1.0). index.html names each image's transfer function
and parameters.

  --slice N                the slice index (z) of the slice figures
  --size N                 rendering size (default 256)
)";

const char * const RankHelp = R"(usage: colorvol rank-tf [IN --labels L.mha] [options]

Scores every transfer function (eq. 13 with its default scale, exponent 1, no background
suppression) against the boundaries of a label image: a voxel is a boundary voxel when one of its
6 face neighbours has another label. For each function: the boundary precision, recall and F1 of
the thresholded opacity at the threshold (of 100) with the best F1, and the opacity contrast
(mean on boundary voxels minus mean elsewhere). Without IN, the photographic phantom and its labels.

  --labels L.mha           the label image on IN's grid
  --size X,Y,Z             phantom size (default 96,96,24)
  --csv FILE               also write the table as CSV
)";

const char * const PhantomHelp = R"(usage: colorvol phantom -o OUT.mha [options]

  --labels L.mha           also write the label image
  --size X,Y,Z             default 128,128,32
  --spacing SX,SY,SZ       default 1,1,1 mm
  --seed N                 noise seed (default 1)
)";

/** The options of one command: name -> value (flags get "1"); repeatable ones accumulate. */
struct Arguments
{
  std::vector<std::string> positional;
  std::map<std::string, std::vector<std::string>> values;

  bool
  Has(const std::string & name) const
  {
    return values.count(name) > 0;
  }
  std::string
  Get(const std::string & name, const std::string & fallback = "") const
  {
    const auto it = values.find(name);
    return it == values.end() ? fallback : it->second.back();
  }
};

Arguments
Parse(int argc,
      char * argv[],
      int first,
      const std::vector<std::string> & withValue,
      const std::vector<std::string> & flags)
{
  Arguments a;
  for (int i = first; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "-o")
    {
      if (i + 1 >= argc)
      {
        throw UsageError("-o needs a file name");
      }
      a.values["-o"].push_back(argv[++i]);
    }
    else if (arg.rfind("--", 0) == 0)
    {
      std::string name = arg, value;
      const auto eq = arg.find('=');
      if (eq != std::string::npos)
      {
        name = arg.substr(0, eq);
        value = arg.substr(eq + 1);
      }
      if (std::find(flags.begin(), flags.end(), name) != flags.end())
      {
        a.values[name].push_back("1");
      }
      else if (std::find(withValue.begin(), withValue.end(), name) != withValue.end())
      {
        if (eq == std::string::npos)
        {
          if (i + 1 >= argc)
          {
            throw UsageError(name + " needs a value");
          }
          value = argv[++i];
        }
        a.values[name].push_back(value);
      }
      else
      {
        throw UsageError("unknown option " + name);
      }
    }
    else
    {
      a.positional.push_back(arg);
    }
  }
  return a;
}

/** The options every command that reads a volume takes (InputHelp). */
const std::vector<std::string> InputOptionNames = { "--spacing", "--direction",  "--region",
                                                    "--slices",  "--background", "--background-tolerance" };

/** Parses a command that reads one input IN: its own options plus the input options. Returns
 * false after printing \a help for --help. */
bool
ParseInputCommand(int argc,
                  char * argv[],
                  std::vector<std::string> withValue,
                  const std::vector<std::string> & flags,
                  const std::string & help,
                  Arguments & a)
{
  withValue.insert(withValue.end(), InputOptionNames.begin(), InputOptionNames.end());
  std::vector<std::string> allFlags = flags;
  allFlags.push_back("--help");
  a = Parse(argc, argv, 2, withValue, allFlags);
  if (a.Has("--help"))
  {
    std::cout << help;
    return false;
  }
  if (a.positional.size() != 1)
  {
    throw UsageError("expects one input, got " + std::to_string(a.positional.size()));
  }
  return true;
}

std::vector<double>
Numbers(const std::string & option, const std::string & text, size_t count)
{
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ','))
  {
    char * end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(x))
    {
      throw UsageError(option + " expects " + std::to_string(count) + " comma-separated numbers, got '" + text + "'");
    }
    v.push_back(x);
  }
  if (v.size() != count)
  {
    throw UsageError(option + " expects " + std::to_string(count) + " comma-separated numbers, got '" + text + "'");
  }
  return v;
}

double
Number(const std::string & option, const std::string & text)
{
  return Numbers(option, text, 1)[0];
}

/** Numbers that are voxel indices or counts: within +-1e9, rounded. */
std::vector<long>
Indices(const std::string & option, const std::string & text, size_t count)
{
  std::vector<long> out;
  for (const double v : Numbers(option, text, count))
  {
    if (!(std::abs(v) <= 1e9))
    {
      throw UsageError(option + " expects voxel indices within +-1e9, got '" + text + "'");
    }
    out.push_back(std::lround(v));
  }
  return out;
}

bool
OnOff(const std::string & option, const std::string & text)
{
  if (text == "on" || text == "1" || text == "yes")
  {
    return true;
  }
  if (text == "off" || text == "0" || text == "no")
  {
    return false;
  }
  throw UsageError(option + " expects on or off, got '" + text + "'");
}

bool
IsDirectory(const std::string & path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool
IsFile(const std::string & path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

/** The last run of digits in a file name (its slice number), or -1. */
long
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

bool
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

struct InputOptions
{
  bool useSlices{ false };
  long sliceFirst{ 0 }, sliceLast{ 0 };
  std::vector<double> spacing;
  std::vector<double> direction;
  std::string region;
};

InputOptions
ReadInputOptions(const Arguments & a)
{
  InputOptions o;
  if (a.Has("--slices"))
  {
    const std::string s = a.Get("--slices");
    const auto dash = s.find('-', 1);
    char * e1 = nullptr;
    char * e2 = nullptr;
    if (dash == std::string::npos)
    {
      throw UsageError("--slices expects a range A-B, got '" + s + "'");
    }
    const std::string first = s.substr(0, dash), last = s.substr(dash + 1);
    o.sliceFirst = std::strtol(first.c_str(), &e1, 10);
    o.sliceLast = std::strtol(last.c_str(), &e2, 10);
    if (first.empty() || last.empty() || *e1 || *e2 || o.sliceLast < o.sliceFirst)
    {
      throw UsageError("--slices expects a range A-B with A <= B, got '" + s + "'");
    }
    o.useSlices = true;
  }
  if (a.Has("--spacing"))
  {
    o.spacing = Numbers("--spacing", a.Get("--spacing"), 3);
    for (const double s : o.spacing)
    {
      if (!(s > 0.0))
      {
        throw UsageError("--spacing expects positive numbers, got '" + a.Get("--spacing") + "'");
      }
    }
  }
  if (a.Has("--direction"))
  {
    o.direction = Numbers("--direction", a.Get("--direction"), 3);
    for (const double d : o.direction)
    {
      if (d != 1.0 && d != -1.0)
      {
        throw UsageError("--direction expects three signs (1 or -1), got '" + a.Get("--direction") + "'");
      }
    }
  }
  o.region = a.Get("--region");
  return o;
}

/** The slice files of a folder, glob or printf pattern, in numeric order. */
std::vector<std::string>
SliceFiles(const std::string & in, const InputOptions & o)
{
  std::vector<std::string> files;
  if (IsDirectory(in))
  {
    if (DIR * dir = ::opendir(in.c_str()))
    {
      while (const dirent * e = ::readdir(dir))
      {
        const std::string name = e->d_name;
        if (IsSliceFile(name))
        {
          files.push_back(in + "/" + name);
        }
      }
      ::closedir(dir);
    }
  }
  else if (in.find_first_of("*?[") != std::string::npos)
  {
    glob_t g;
    if (::glob(in.c_str(), 0, nullptr, &g) == 0)
    {
      for (size_t i = 0; i < g.gl_pathc; ++i)
      {
        files.push_back(g.gl_pathv[i]);
      }
    }
    ::globfree(&g);
  }
  else if (in.find('%') != std::string::npos)
  {
    const long first = o.useSlices ? o.sliceFirst : 0, last = o.useSlices ? o.sliceLast : 99999;
    for (long n = first; n <= last; ++n)
    {
      char name[4096];
      std::snprintf(name, sizeof(name), in.c_str(), int(n));
      if (IsFile(name))
      {
        files.push_back(name);
      }
    }
  }
  std::sort(files.begin(), files.end(), [](const std::string & a, const std::string & b) {
    const long na = SliceNumber(a), nb = SliceNumber(b);
    return na != nb ? na < nb : a < b;
  });
  if (o.useSlices)
  {
    files.erase(std::remove_if(files.begin(),
                               files.end(),
                               [&o](const std::string & f) {
                                 const long n = SliceNumber(f);
                                 return n < o.sliceFirst || n > o.sliceLast;
                               }),
                files.end());
  }
  return files;
}

/** An ITK exception's description as one readable line: "Class: message", without ITK's
 * "ITK ERROR: " prefix and the object's address. */
std::string
Describe(const itk::ExceptionObject & e)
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

/** A resource cap for shared machines (and the fuzzers): with COLORVOL_MAX_VOXELS=N set, the tool
 * refuses any volume (read or made) or rendering with more than N voxels or pixels. */
void
CheckVoxelBudget(double count, const std::string & what)
{
  const char * cap = std::getenv("COLORVOL_MAX_VOXELS");
  if (cap && *cap && count > std::atof(cap))
  {
    throw Failure(what + " has " + std::to_string(static_cast<long long>(count)) +
                  " voxels, more than COLORVOL_MAX_VOXELS=" + cap);
  }
}

/** The size of a file in bytes, or -1. */
long long
FileSize(const std::string & path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? static_cast<long long>(st.st_size) : -1;
}

/** A MetaImage (.mha/.mhd) whose pixel data (raw, or compressed with CompressedDataSize) is shorter
 * than its header says: ITK 5.2's
 * MetaIO only prints a warning and returns a partly filled image, so the tool checks first. */
void
CheckMetaImageComplete(const std::string & path, const itk::ImageIOBase * io)
{
  const auto dot = path.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  if (ext != ".mha" && ext != ".mhd")
  {
    return;
  }
  std::ifstream header(path, std::ios::binary);
  std::string line, dataFile;
  bool compressed = false;
  long long compressedSize = -1, headerBytes = 0;
  while (std::getline(header, line))
  {
    headerBytes += static_cast<long long>(line.size()) + 1;
    const auto eq = line.find('=');
    if (eq == std::string::npos)
    {
      continue;
    }
    std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    key.erase(key.find_last_not_of(" \t\r") + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    value.erase(value.find_last_not_of(" \t\r") + 1);
    if (key == "DimSize")
    {
      std::istringstream tokens(value);
      std::string t;
      while (tokens >> t)
      {
        if (t.find_first_not_of("0123456789") != std::string::npos || std::atoll(t.c_str()) <= 0)
        {
          throw Failure("cannot read '" + path + "': DimSize '" + value + "' is not a list of sizes >= 1");
        }
      }
    }
    if (key == "CompressedDataSize")
    {
      compressedSize = std::atoll(value.c_str());
    }
    if (key == "CompressedData")
    {
      compressed = value == "True" || value == "true" || value == "1";
    }
    if (key == "ElementDataFile")
    {
      dataFile = value;
      break; // the last header line
    }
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
      throw Failure("cannot read '" + path + "': its data file '" + dataFile + "' does not exist");
    }
  }
  else
  {
    return;
  }
  const long long expected = compressed ? compressedSize : static_cast<long long>(io->GetImageSizeInBytes());
  if (available < expected)
  {
    throw Failure("cannot read '" + path + "': truncated, " + std::to_string(std::max(available, 0LL)) + " of " +
                  std::to_string(expected) + " bytes of " + (compressed ? "compressed " : "") + "pixel data");
  }
}

/** PNGs and JPEGs are read through OpenImageIO only: ITK 5.2's PNG reader aborts the process on a
 * corrupt file (libpng's error without a recovery point), and its JPEG IO crashes in jpeg_destroy
 * on one, already in CanReadFile while the factory probes a file (all found by the slice-stack
 * fuzzer, also under other file name extensions). So the tool unregisters ITK's PNG and JPEG
 * factories; OpenImageIO's (registered in main) reads those formats and reports corrupt files. */
void
UseOpenImageIOForPNGAndJPEG()
{
  for (auto * f : itk::ObjectFactoryBase::GetRegisteredFactories())
  {
    const std::string name = f->GetNameOfClass();
    if (name == "PNGImageIOFactory" || name == "JPEGImageIOFactory")
    {
      itk::ObjectFactoryBase::UnRegisterFactory(f);
    }
  }
}

/** The IO that reads \a path, chosen by content (ITK's factory), or null. A TIFF with one page (a
 * slice) is read through OpenImageIO too: ITK 5.2's TIFFImageIO overflows a heap buffer while
 * copying the tags of a corrupt file (found by the slice-stack fuzzer). Multi-page TIFF volumes,
 * which OpenImageIO reads only page by page, stay with ITK once OpenImageIO has opened them. */
itk::ImageIOBase::Pointer
CreateReadIO(const std::string & path)
{
  const ColorVolumeIO::QuietStandardError quiet; // libtiff and friends print while probing
  itk::ImageIOBase::Pointer io =
    itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::ImageIOFactory::IOFileModeEnum::ReadMode);
  if (io && std::strcmp(io->GetNameOfClass(), "TIFFImageIO") == 0)
  {
    auto in = OIIO::ImageInput::open(path);
    if (!in)
    {
      throw Failure("cannot read '" + path + "': " + OIIO::geterror());
    }
    const bool pages = in->seek_subimage(1, 0);
    in->close();
    if (!pages)
    {
      return itk::OpenImageIOImageIO::New().GetPointer();
    }
  }
  return io;
}

/** The header of one image file (size, channels), or a Failure naming the file. */
itk::ImageIOBase::Pointer
ReadHeader(const std::string & path)
{
  if (FileSize(path) == 0)
  {
    throw Failure("cannot read '" + path + "': the file is empty");
  }
  if (::access(path.c_str(), R_OK) != 0)
  {
    throw Failure("cannot read '" + path + "': permission denied");
  }
  auto io = CreateReadIO(path);
  if (!io)
  {
    throw Failure("cannot read '" + path + "': not an image format ITK or OpenImageIO recognises");
  }
  io->SetFileName(path);
  try
  {
    // libpng and libtiff print their own diagnostics; the error below is the one line that counts.
    const ColorVolumeIO::QuietStandardError quiet;
    io->ReadImageInformation();
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure("cannot read '" + path + "': " + Describe(e));
  }
  // A header may claim more voxels than any byte count holds (a corrupt or hostile file).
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
    throw Failure("cannot read '" + path + "': its header claims " + size + " voxels of " +
                  std::to_string(io->GetNumberOfComponents()) + " components, " +
                  (bytes == 0 ? "an empty or overflowing (over 2^64) byte count" : "more than 1 PiB"));
  }
  CheckVoxelBudget(static_cast<double>(bytes / io->GetComponentSize() / io->GetNumberOfComponents()), "'" + path + "'");
  CheckMetaImageComplete(path, io);
  return io;
}

/** A slice stack must be one grid: the same size and channel count in every slice, numbers
 * evenly spaced (a missing slice would silently shift everything after it). */
void
CheckSliceStack(const std::vector<std::string> & files)
{
  std::vector<long> numbers;
  for (const auto & f : files)
  {
    numbers.push_back(SliceNumber(f));
  }
  if (files.size() >= 3 && std::find(numbers.begin(), numbers.end(), -1L) == numbers.end())
  {
    const long step = numbers[1] - numbers[0];
    for (size_t i = 2; i < numbers.size(); ++i)
    {
      if (numbers[i] - numbers[i - 1] != step)
      {
        throw Failure("slice numbering has a gap: '" + files[i - 1] + "' is followed by '" + files[i] + "' (step " +
                      std::to_string(numbers[i] - numbers[i - 1]) + ", before " + std::to_string(step) + ")");
      }
    }
  }
  itk::ImageIOBase::Pointer first;
  for (const auto & f : files)
  {
    auto io = ReadHeader(f);
    if (io->GetNumberOfDimensions() > 2 && io->GetDimensions(2) > 1)
    {
      throw Failure("slice '" + f + "' is a volume (" + std::to_string(io->GetDimensions(2)) +
                    " slices), not a 2-D image");
    }
    if (!first)
    {
      first = io;
      continue;
    }
    if (std::strcmp(io->GetNameOfClass(), first->GetNameOfClass()) != 0)
    {
      throw Failure("slice '" + f + "' is read by " + io->GetNameOfClass() + ", the first slice '" + files[0] +
                    "' by " + first->GetNameOfClass() + ": a stack is one format");
    }
    if (io->GetDimensions(0) != first->GetDimensions(0) || io->GetDimensions(1) != first->GetDimensions(1))
    {
      throw Failure("slice '" + f + "' is " + std::to_string(io->GetDimensions(0)) + "x" +
                    std::to_string(io->GetDimensions(1)) + ", the first slice '" + files[0] + "' is " +
                    std::to_string(first->GetDimensions(0)) + "x" + std::to_string(first->GetDimensions(1)));
    }
    if (io->GetNumberOfComponents() != first->GetNumberOfComponents())
    {
      throw Failure("slice '" + f + "' has " + std::to_string(io->GetNumberOfComponents()) +
                    " channels, the first slice '" + files[0] + "' has " +
                    std::to_string(first->GetNumberOfComponents()));
    }
  }
}

RGBImage::Pointer
ReadInput(const std::string & in, const InputOptions & o)
{
  RGBImage::Pointer image;
  const bool stack = IsDirectory(in) || in.find_first_of("*?[%") != std::string::npos;
  try
  {
    if (stack)
    {
      const auto files = SliceFiles(in, o);
      if (files.empty())
      {
        throw Failure("no slice files match '" + in + "'" + (o.useSlices ? " within --slices" : ""));
      }
      CheckSliceStack(files);
      {
        const auto first = ReadHeader(files[0]);
        CheckVoxelBudget(double(first->GetDimensions(0)) * first->GetDimensions(1) * double(files.size()),
                         "the slice stack '" + in + "'");
      }
      auto reader = itk::ImageSeriesReader<RGBImage>::New();
      reader->SetFileNames(files);
      reader->SetImageIO(CreateReadIO(files[0])); // CheckSliceStack: every slice has this format
      const ColorVolumeIO::QuietStandardError quiet;
      reader->Update();
      image = reader->GetOutput();
    }
    else
    {
      if (!IsFile(in))
      {
        struct stat st;
        throw Failure(
          "input '" + in + "' " +
          (::stat(in.c_str(), &st) == 0 ? "is not a regular file (a device, pipe or socket)" : "does not exist"));
      }
      ReadHeader(in);
      auto reader = itk::ImageFileReader<RGBImage>::New();
      reader->SetFileName(in);
      reader->SetImageIO(CreateReadIO(in));
      {
        const ColorVolumeIO::QuietStandardError quiet;
        reader->Update();
      }
      image = reader->GetOutput();
      if (o.useSlices)
      {
        auto region = image->GetLargestPossibleRegion();
        if (o.sliceFirst < region.GetIndex(2) ||
            o.sliceLast >= region.GetIndex(2) + static_cast<long>(region.GetSize(2)))
        {
          throw Failure("--slices " + std::to_string(o.sliceFirst) + "-" + std::to_string(o.sliceLast) +
                        " is outside the volume's " + std::to_string(region.GetSize(2)) + " slices");
        }
        region.SetIndex(2, o.sliceFirst);
        region.SetSize(2, static_cast<itk::SizeValueType>(o.sliceLast - o.sliceFirst + 1));
        image = R::Extract(image, region);
      }
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure("cannot read '" + in + "': " + Describe(e));
  }
  image->DisconnectPipeline();
  if (!o.spacing.empty())
  {
    const double s[3] = { o.spacing[0], o.spacing[1], o.spacing[2] };
    image->SetSpacing(s);
  }
  if (!o.direction.empty())
  {
    RGBImage::DirectionType d;
    d.SetIdentity();
    for (unsigned int k = 0; k < 3; ++k)
    {
      d(k, k) = o.direction[k];
    }
    image->SetDirection(d);
  }
  if (!o.region.empty() && o.region != "auto")
  {
    auto region = image->GetLargestPossibleRegion();
    const std::string r = o.region;
    long x = 0, y = 0, w = 0, h = 0;
    if (r.rfind("center:", 0) == 0)
    {
      const auto xpos = r.find('x', 7);
      if (xpos == std::string::npos)
      {
        throw UsageError("--region center: expects center:WxH, got '" + r + "'");
      }
      w = Indices("--region", r.substr(7, xpos - 7), 1)[0];
      h = Indices("--region", r.substr(xpos + 1), 1)[0];
      x = region.GetIndex(0) + (static_cast<long>(region.GetSize(0)) - w) / 2;
      y = region.GetIndex(1) + (static_cast<long>(region.GetSize(1)) - h) / 2;
    }
    else
    {
      const auto v = Indices("--region", r, 4);
      x = v[0], y = v[1], w = v[2], h = v[3];
    }
    itk::ImageRegion<3> wanted = region;
    wanted.SetIndex(0, x);
    wanted.SetIndex(1, y);
    wanted.SetSize(0, static_cast<itk::SizeValueType>(std::max(w, 0L)));
    wanted.SetSize(1, static_cast<itk::SizeValueType>(std::max(h, 0L)));
    if (w <= 0 || h <= 0 || !region.IsInside(wanted))
    {
      std::ostringstream os;
      os << "--region " << r << " is not inside the " << region.GetSize(0) << "x" << region.GetSize(1) << " slices";
      throw Failure(os.str());
    }
    image = R::Extract(image, wanted);
  }
  return image;
}

itk::RGBPixel<unsigned char>
BackgroundColor(const std::string & text, const RGBImage * image, bool & suppress)
{
  suppress = true;
  if (text == "none")
  {
    suppress = false;
    return R::White();
  }
  if (text.empty() || text == "auto")
  {
    return R::EstimateBackground(image);
  }
  if (text == "white")
  {
    return R::White();
  }
  if (text == "blue")
  {
    return R::PhantomBackground();
  }
  const auto v = Numbers("--background", text, 3);
  unsigned char c[3];
  for (int k = 0; k < 3; ++k)
  {
    if (v[k] < 0 || v[k] > 255)
    {
      throw UsageError("--background R,G,B expects values in 0..255, got '" + text + "'");
    }
    c[k] = static_cast<unsigned char>(std::lround(v[k]));
  }
  return itk::RGBPixel<unsigned char>(c);
}

/** --region auto: the box around everything farther than 20 codes from the background. */
RGBImage::Pointer
AutoRegion(const Arguments & a, RGBImage::Pointer image)
{
  if (a.Get("--region") != "auto")
  {
    return image;
  }
  bool suppress = true;
  const auto background = BackgroundColor(a.Get("--background", "auto"), image, suppress);
  return R::Extract(image, R::ForegroundRegion(image, background));
}

R::OpacityOptions
ReadOpacityOptions(const Arguments & a, const RGBImage * image, std::string & tf)
{
  tf = a.Get("--tf", "luv-grad");
  const auto & names = R::TransferFunctionNames();
  if (std::find(names.begin(), names.end(), tf) == names.end())
  {
    std::string list;
    for (const auto & n : names)
    {
      list += (list.empty() ? "" : ", ") + n;
    }
    throw UsageError("--tf expects one of " + list + ", got '" + tf + "'");
  }
  R::OpacityOptions o;
  o.scale = a.Has("--scale") ? Number("--scale", a.Get("--scale")) : R::DefaultScale(tf);
  o.exponent = a.Has("--exponent") ? Number("--exponent", a.Get("--exponent")) : 1.0;
  if (!(o.scale >= 0.0))
  {
    throw UsageError("--scale expects a number >= 0, got '" + a.Get("--scale") + "'");
  }
  if (!(o.exponent > 0.0))
  {
    throw UsageError("--exponent expects a number > 0, got '" + a.Get("--exponent") + "'");
  }
  if (a.Has("--background-tolerance"))
  {
    o.backgroundTolerance = Number("--background-tolerance", a.Get("--background-tolerance"));
  }
  o.background = BackgroundColor(a.Get("--background", "auto"), image, o.suppressBackground);
  return o;
}

/** Output path: required, not one of the inputs, in a folder that exists. */
std::string
OutputPath(const Arguments & a, const std::string & input = "")
{
  if (!a.Has("-o"))
  {
    throw UsageError("-o OUT is required");
  }
  const std::string out = a.Get("-o");
  const auto slash = out.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : out.substr(0, std::max<size_t>(slash, 1));
  if (!IsDirectory(folder))
  {
    throw Failure("output folder '" + folder + "' does not exist");
  }
  // access() says yes to root everywhere; creating a file is the real test (read-only mounts, /proc).
  const std::string probe = folder + "/.colorvol-probe-" + std::to_string(::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (::access(folder.c_str(), W_OK) != 0 || fd < 0)
  {
    const std::string why = std::strerror(errno);
    if (fd >= 0)
    {
      ::close(fd);
      ::unlink(probe.c_str());
    }
    throw Failure("output folder '" + folder + "' is not writable (" + why + ")");
  }
  ::close(fd);
  ::unlink(probe.c_str());
  char resolvedOut[PATH_MAX], resolvedIn[PATH_MAX];
  if (!input.empty() && ::realpath(input.c_str(), resolvedIn) && ::realpath(out.c_str(), resolvedOut) &&
      std::string(resolvedIn) == resolvedOut)
  {
    throw Failure("output '" + out + "' is the input; refusing to overwrite it");
  }
  // A stack (folder, glob or pattern): the output must not be one of its slices.
  if (!input.empty() && (IsDirectory(input) || input.find_first_of("*?[%") != std::string::npos) &&
      ::realpath(out.c_str(), resolvedOut))
  {
    for (const auto & slice : SliceFiles(input, InputOptions{}))
    {
      if (::realpath(slice.c_str(), resolvedIn) && std::string(resolvedIn) == resolvedOut)
      {
        throw Failure("output '" + out + "' is one of the input's slices; refusing to overwrite it");
      }
    }
  }
  return out;
}

/** A progress bar on stderr from ITK progress events. */
class ProgressBar : public itk::Command
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ProgressBar);
  using Self = ProgressBar;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  std::string label;
  void
  Execute(itk::Object * caller, const itk::EventObject & event) override
  {
    Execute(static_cast<const itk::Object *>(caller), event);
  }
  void
  Execute(const itk::Object * caller, const itk::EventObject & event) override
  {
    if (itk::ProgressEvent().CheckEvent(&event))
    {
      const int percent = int(100.0f * static_cast<const itk::ProcessObject *>(caller)->GetProgress());
      if (percent != m_Last)
      {
        m_Last = percent;
        std::cerr << "\r" << label << " [" << std::string(percent / 5, '#') << std::string(20 - percent / 5, ' ')
                  << "] " << percent << "%" << (percent >= 100 ? "\n" : "") << std::flush;
      }
    }
  }

protected:
  ProgressBar() = default;

private:
  int m_Last{ -1 };
};

int
Render(int argc, char * argv[])
{
  Arguments a;
  if (!ParseInputCommand(argc,
                         argv,
                         { "--tf",
                           "--scale",
                           "--exponent",
                           "--view",
                           "--up",
                           "--size",
                           "--zoom",
                           "--sample-distance",
                           "--shading",
                           "--shadows",
                           "--crop",
                           "--clip" },
                         { "--perspective", "--quiet" },
                         std::string(RenderHelp) + InputHelp,
                         a))
  {
    return 0;
  }
  const std::string out = OutputPath(a, a.positional[0]);
  auto image = AutoRegion(a, ReadInput(a.positional[0], ReadInputOptions(a)));
  std::string tf;
  const auto options = ReadOpacityOptions(a, image, tf);

  auto caster = R::Caster::New();
  caster->SetColorImage(image);
  const std::string view = a.Get("--view", "left");
  const std::map<std::string, R::Caster::ViewEnum> presets = {
    { "left", R::Caster::ViewEnum::Left },         { "right", R::Caster::ViewEnum::Right },
    { "anterior", R::Caster::ViewEnum::Anterior }, { "posterior", R::Caster::ViewEnum::Posterior },
    { "superior", R::Caster::ViewEnum::Superior }, { "inferior", R::Caster::ViewEnum::Inferior },
    { "top", R::Caster::ViewEnum::Superior },      { "side", R::Caster::ViewEnum::Left }
  };
  if (presets.count(view))
  {
    caster->SetView(presets.at(view));
  }
  else
  {
    const auto v = Numbers("--view", view, 3);
    caster->SetViewDirection(itk::Vector<double, 3>(v.data()));
    caster->SetViewUp(std::abs(v[2]) > 0.9 * std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                        ? R::Caster::VectorType(itk::Vector<double, 3>(std::vector<double>{ 0, -1, 0 }.data()))
                        : R::Caster::VectorType(itk::Vector<double, 3>(std::vector<double>{ 0, 0, 1 }.data())));
  }
  if (a.Has("--up"))
  {
    caster->SetViewUp(itk::Vector<double, 3>(Numbers("--up", a.Get("--up"), 3).data()));
  }
  const std::string size = a.Get("--size", "512");
  const auto xpos = size.find('x');
  const double w = Number("--size", xpos == std::string::npos ? size : size.substr(0, xpos));
  const double h = xpos == std::string::npos ? w : Number("--size", size.substr(xpos + 1));
  if (!(w >= 1 && h >= 1 && w <= 16384 && h <= 16384))
  {
    throw UsageError("--size expects N or WxH between 1 and 16384, got '" + size + "'");
  }
  CheckVoxelBudget(w * h, "the rendering (--size " + size + ")");
  caster->SetOutputSize({ { itk::SizeValueType(w), itk::SizeValueType(h) } });
  if (a.Has("--zoom"))
  {
    caster->SetZoom(Number("--zoom", a.Get("--zoom")));
  }
  if (a.Has("--perspective"))
  {
    caster->SetProjection(R::Caster::ProjectionEnum::Perspective);
  }
  if (a.Has("--sample-distance"))
  {
    caster->SetSampleDistance(Number("--sample-distance", a.Get("--sample-distance")));
  }
  caster->SetShading(OnOff("--shading", a.Get("--shading", "on")));
  caster->SetShadows(OnOff("--shadows", a.Get("--shadows", "off")));
  if (a.Has("--crop"))
  {
    const auto c = Indices("--crop", a.Get("--crop"), 6);
    itk::ImageRegion<3> crop;
    for (unsigned int k = 0; k < 3; ++k)
    {
      const long lo = std::min(c[k], c[k + 3]), hi = std::max(c[k], c[k + 3]);
      crop.SetIndex(k, lo);
      crop.SetSize(k, static_cast<itk::SizeValueType>(hi - lo + 1));
    }
    caster->SetCropRegion(crop);
  }
  if (a.values.count("--clip"))
  {
    for (const auto & text : a.values.at("--clip"))
    {
      const auto c = Numbers("--clip", text, 6);
      itk::Point<double, 3> p;
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
      caster->AddClipPlane(p, itk::Vector<double, 3>(std::vector<double>{ c[3], c[4], c[5] }.data()));
    }
  }
  itk::FixedArray<double, 4> background;
  background.Fill(0.0);
  caster->SetBackground(background);

  auto opacity = R::TransferFunctionOpacity(image, tf, options);
  caster->SetOpacityImage(opacity);
  if (!a.Has("--quiet"))
  {
    auto bar = ProgressBar::New();
    bar->label = "colorvol render";
    caster->AddObserver(itk::ProgressEvent(), bar);
  }
  try
  {
    caster->Update();
    ColorVolumeIO::WriteAtomically(caster->GetOutput(), out);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(Describe(e));
  }
  std::cout << out << "\n";
  return 0;
}

int
Opacity(int argc, char * argv[])
{
  Arguments a;
  if (!ParseInputCommand(
        argc, argv, { "--tf", "--scale", "--exponent", "--gradient" }, {}, std::string(OpacityHelp) + InputHelp, a))
  {
    return 0;
  }
  const std::string out = OutputPath(a, a.positional[0]);
  auto image = AutoRegion(a, ReadInput(a.positional[0], ReadInputOptions(a)));
  std::string tf;
  const auto options = ReadOpacityOptions(a, image, tf);
  R::GradientImage::Pointer gradient;
  try
  {
    auto opacity = R::TransferFunctionOpacity(image, tf, options, a.Has("--gradient") ? &gradient : nullptr);
    ColorVolumeIO::WriteAtomically(opacity.GetPointer(), out);
    std::cout << out << "\n";
    if (a.Has("--gradient"))
    {
      if (!gradient)
      {
        throw UsageError("--gradient needs a gradient transfer function (rgb-*, luv-*), not --tf " + tf);
      }
      Arguments g;
      g.values["-o"].push_back(a.Get("--gradient"));
      const std::string gpath = OutputPath(g, a.positional[0]);
      ColorVolumeIO::WriteAtomically(gradient.GetPointer(), gpath);
      std::cout << gpath << "\n";
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(Describe(e));
  }
  return 0;
}

int
Phantom(int argc, char * argv[])
{
  const Arguments a = Parse(argc, argv, 2, { "--labels", "--size", "--spacing", "--seed" }, { "--help" });
  if (a.Has("--help"))
  {
    std::cout << PhantomHelp;
    return 0;
  }
  if (!a.positional.empty())
  {
    throw UsageError("takes no input, got '" + a.positional[0] + "'");
  }
  const std::string out = OutputPath(a);
  using Source = itk::PhotographicPhantomImageSource<RGBImage>;
  auto source = Source::New();
  const auto size = Numbers("--size", a.Get("--size", "128,128,32"), 3);
  const auto spacing = Numbers("--spacing", a.Get("--spacing", "1,1,1"), 3);
  double voxels = 1.0;
  for (unsigned int k = 0; k < 3; ++k)
  {
    if (!(size[k] >= 1 && size[k] <= 100000 && size[k] == std::floor(size[k])))
    {
      throw UsageError("--size expects three whole numbers in 1..100000, got '" + a.Get("--size") + "'");
    }
    if (!(spacing[k] > 0))
    {
      throw UsageError("--spacing expects positive numbers, got '" + a.Get("--spacing") + "'");
    }
    voxels *= size[k];
  }
  CheckVoxelBudget(voxels, "--size " + a.Get("--size"));
  if (voxels > 4e9)
  {
    throw Failure("--size " + a.Get("--size") + " is " + std::to_string(voxels) +
                  " voxels; write volumes that large through a streaming pipeline");
  }
  source->SetSize({ { itk::SizeValueType(size[0]), itk::SizeValueType(size[1]), itk::SizeValueType(size[2]) } });
  Source::SpacingType s;
  for (unsigned int k = 0; k < 3; ++k)
  {
    s[k] = spacing[k];
  }
  source->SetSpacing(s);
  if (a.Has("--seed"))
  {
    source->SetSeed(static_cast<uint32_t>(Number("--seed", a.Get("--seed"))));
  }
  try
  {
    source->Update();
    ColorVolumeIO::WriteAtomically(source->GetOutput(), out);
    std::cout << out << "\n";
    if (a.Has("--labels"))
    {
      Arguments l;
      l.values["-o"].push_back(a.Get("--labels"));
      const std::string lpath = OutputPath(l);
      ColorVolumeIO::WriteAtomically(source->GetLabelOutput(), lpath);
      std::cout << lpath << "\n";
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(Describe(e));
  }
  return 0;
}
/** One slice of a volume as a one-slice volume (the 3-D filters then treat it as the paper's 2-D
 * slice: the dot products have no neighbours across it, the gradient's z component is 0). */
RGBImage::Pointer
OneSlice(const RGBImage * image, long z)
{
  auto region = image->GetLargestPossibleRegion();
  region.SetIndex(2, region.GetIndex(2) + z);
  region.SetSize(2, 1);
  return R::Extract(image, region);
}

template <typename TPixel>
typename itk::Image<TPixel, 2>::Pointer
Flatten(const itk::Image<TPixel, 3> * image)
{
  using Out = itk::Image<TPixel, 2>;
  auto out = Out::New();
  out->SetRegions(typename Out::SizeType{
    { image->GetLargestPossibleRegion().GetSize(0), image->GetLargestPossibleRegion().GetSize(1) } });
  out->Allocate();
  std::copy(image->GetBufferPointer(),
            image->GetBufferPointer() + out->GetBufferedRegion().GetNumberOfPixels(),
            out->GetBufferPointer());
  return out;
}

int
Figures(int argc, char * argv[])
{
  Arguments a;
  if (!ParseInputCommand(argc, argv, { "--slice", "--size" }, {}, std::string(FiguresHelp) + InputHelp, a))
  {
    return 0;
  }
  if (!a.Has("-o"))
  {
    throw UsageError("-o DIR is required");
  }
  const std::string dir = a.Get("-o");
  if (!IsDirectory(dir) && ::mkdir(dir.c_str(), 0755) != 0)
  {
    throw Failure("cannot create the output folder '" + dir + "'");
  }
  auto image = AutoRegion(a, ReadInput(a.positional[0], ReadInputOptions(a)));
  const long depth = static_cast<long>(image->GetLargestPossibleRegion().GetSize(2));
  const double zValue = a.Has("--slice") ? Number("--slice", a.Get("--slice")) : double(depth / 2);
  const long z = std::abs(zValue) < 1e9 ? std::lround(zValue) : -1;
  if (z < 0 || z >= depth)
  {
    throw Failure("--slice " + std::to_string(z) + " is outside the volume's " + std::to_string(depth) + " slices");
  }
  const double sizeValue = Number("--size", a.Get("--size", "256"));
  if (!(sizeValue >= 8 && sizeValue <= 4096))
  {
    throw UsageError("--size expects a number in 8..4096, got '" + a.Get("--size") + "'");
  }
  const auto size = static_cast<unsigned int>(std::lround(sizeValue));
  CheckVoxelBudget(double(size) * size, "a figure (--size " + a.Get("--size", "256") + ")");
  std::string tfDummy;
  auto options = ReadOpacityOptions(a, image, tfDummy); // background
  struct Entry
  {
    std::string file, figure, what;
  };
  std::vector<Entry> entries;
  const auto write2D =
    [&](const auto * img, const std::string & file, const std::string & figure, const std::string & what) {
      ColorVolumeIO::WriteAtomically(img, dir + "/" + file);
      entries.push_back({ file, figure, what });
      std::cout << dir << "/" << file << "\n";
    };
  try
  {
    // The slice figures.
    auto slice = OneSlice(image, z);
    write2D(Flatten(slice.GetPointer()).GetPointer(),
            "fig1_slice.png",
            "Fig. 1a",
            "the photograph, slice " + std::to_string(z));
    const std::map<std::string, std::string> figureOf = { { "L", "Fig. 2b" },
                                                          { "u", "Fig. 2c" },
                                                          { "v", "Fig. 2d" },
                                                          { "rgb-grad", "Fig. 6a" },
                                                          { "luv-grad", "Fig. 6b" },
                                                          { "rgb-dot16", "Fig. 8 (eq. 16)" },
                                                          { "rgb-dot17", "Fig. 8 (eq. 17)" },
                                                          { "rgb-dot18", "Fig. 8a" },
                                                          { "luv-dot16", "Fig. 8 (eq. 16)" },
                                                          { "luv-dot17", "Fig. 8 (eq. 17)" },
                                                          { "luv-dot18", "Fig. 8b" } };
    for (const auto & tf : R::TransferFunctionNames())
    {
      R::OpacityOptions o = options;
      o.scale = R::DefaultScale(tf);
      o.exponent = 1.0;
      const auto opacity = Flatten(R::TransferFunctionOpacity(slice, tf, o).GetPointer());
      auto gray = itk::Image<unsigned char, 2>::New();
      gray->SetRegions(opacity->GetLargestPossibleRegion());
      gray->Allocate();
      const size_t n = gray->GetBufferedRegion().GetNumberOfPixels();
      for (size_t i = 0; i < n; ++i)
      {
        gray->GetBufferPointer()[i] = static_cast<unsigned char>(std::lround(255.0 * opacity->GetBufferPointer()[i]));
      }
      std::ostringstream what;
      what << "opacity " << tf << ", eq. 13 scale " << o.scale << ", exponent 1";
      const std::string prefix = figureOf.at(tf).substr(5, 1) == "2"   ? "fig2_"
                                 : figureOf.at(tf).substr(5, 1) == "6" ? "fig6_"
                                                                       : "fig8_";
      write2D(gray.GetPointer(), prefix + tf + ".png", figureOf.at(tf), what.str());
      if (tf == "rgb-grad" || tf == "luv-grad" || tf == "rgb-dot18" || tf == "luv-dot18")
      {
        // Fig. 7: the opacity as an opaque yellow-green layer over the photograph.
        auto composite = Flatten(slice.GetPointer());
        const double layer[3] = { 200, 230, 40 };
        for (size_t i = 0; i < n; ++i)
        {
          const double alpha = opacity->GetBufferPointer()[i];
          auto & p = composite->GetBufferPointer()[i];
          for (int c = 0; c < 3; ++c)
          {
            p[c] = static_cast<unsigned char>(std::lround((1.0 - alpha) * p[c] + alpha * layer[c]));
          }
        }
        write2D(composite.GetPointer(),
                "fig7_" + tf + ".png",
                "Fig. 7",
                "yellow-green layer of opacity " + tf + " over the slice");
      }
    }
    // The volume renderings.
    struct Shot
    {
      std::string tf, figure;
      double exponent;
      bool top, cut;
    };
    const std::vector<Shot> shots = {
      { "L", "Fig. 9a", 1.0, false, false },         { "u", "Fig. 9b", 1.0, false, false },
      { "v", "Fig. 9c", 1.0, false, false },         { "rgb-grad", "Fig. 9d", 1.0, false, false },
      { "luv-grad", "Fig. 9e", 1.0, false, false },  { "u", "Fig. 10b", 1.0, false, true },
      { "rgb-dot18", "Fig. 10c", 1.0, false, true }, { "luv-dot18", "Fig. 10d", 1.0, false, true },
      { "luv-grad", "Fig. 11a", 1.2, false, false }, { "luv-grad", "Fig. 11b", 0.9, false, false },
      { "luv-grad", "Fig. 11c", 0.5, true, false },  { "luv-grad", "Fig. 11d", 1.0, true, false }
    };
    for (const auto & shot : shots)
    {
      R::OpacityOptions o = options;
      o.scale = R::DefaultScale(shot.tf);
      o.exponent = shot.exponent;
      const auto render = R::Render(image, R::TransferFunctionOpacity(image, shot.tf, o), shot.top, shot.cut, size);
      std::string figure = shot.figure;
      std::replace(figure.begin(), figure.end(), ' ', '_');
      figure.erase(std::remove(figure.begin(), figure.end(), '.'), figure.end());
      std::ostringstream what;
      what << "rendering, opacity " << shot.tf << ", eq. 13 scale " << o.scale << ", exponent " << shot.exponent << ", "
           << (shot.top ? "top (superior) view" : "side (left) view")
           << (shot.cut ? ", cut away through the middle" : "");
      ColorVolumeIO::WriteAtomically(render.GetPointer(), dir + "/" + figure + "_" + shot.tf + ".png");
      entries.push_back({ figure + "_" + shot.tf + ".png", shot.figure, what.str() });
      std::cout << dir << "/" << figure << "_" << shot.tf << ".png\n";
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(Describe(e));
  }
  // The contact sheet.
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>colorvol figures</title>"
       << "<style>body{font-family:sans-serif;background:#222;color:#eee}figure{display:inline-block;margin:8px;"
       << "vertical-align:top;width:280px}img{max-width:270px;background:#000}</style></head><body>\n"
       << "<h1>Ebert et al. 2002, figure set on "
       << a.positional[0].substr(a.positional[0].find_last_of('/', a.positional[0].size() - 2) + 1) << "</h1>\n";
  for (const auto & e : entries)
  {
    html << "<figure><img src=\"" << e.file << "\" alt=\"" << e.what << "\"><figcaption><b>" << e.figure
         << "</b>: " << e.what << " <code>" << e.file << "</code></figcaption></figure>\n";
  }
  html << "</body></html>\n";
  const std::string index = dir + "/index.html";
  try
  {
    ColorVolumeIO::WriteTextAtomically(html.str(), index);
  }
  catch (const std::exception &)
  {
    throw Failure("cannot write '" + index + "'");
  }
  std::cout << index << "\n";
  return 0;
}

int
RankTF(int argc, char * argv[])
{
  const Arguments a = Parse(argc, argv, 2, { "--labels", "--size", "--csv", "--spacing", "--direction" }, { "--help" });
  if (a.Has("--help"))
  {
    std::cout << RankHelp;
    return 0;
  }
  using LabelImage = itk::Image<unsigned char, 3>;
  RGBImage::Pointer image;
  LabelImage::Pointer labels;
  if (a.positional.empty())
  {
    auto source = itk::PhotographicPhantomImageSource<RGBImage>::New();
    const auto size = Numbers("--size", a.Get("--size", "96,96,24"), 3);
    for (const double v : size)
    {
      if (!(v >= 3 && v <= 1024 && v == std::floor(v)))
      {
        throw UsageError("--size expects three whole numbers in 3..1024, got '" + a.Get("--size") + "'");
      }
    }
    CheckVoxelBudget(size[0] * size[1] * size[2], "--size " + a.Get("--size", "96,96,24"));
    source->SetSize({ { itk::SizeValueType(size[0]), itk::SizeValueType(size[1]), itk::SizeValueType(size[2]) } });
    source->Update();
    image = source->GetOutput();
    labels = source->GetLabelOutput();
  }
  else
  {
    if (a.positional.size() != 1 || !a.Has("--labels"))
    {
      throw UsageError("expects IN --labels L.mha, or nothing for the phantom");
    }
    image = ReadInput(a.positional[0], ReadInputOptions(a));
    const std::string labelPath = a.Get("--labels");
    if (!IsFile(labelPath))
    {
      throw Failure("--labels '" + labelPath + "' does not exist or is not a regular file");
    }
    ReadHeader(labelPath);
    try
    {
      auto reader = itk::ImageFileReader<LabelImage>::New();
      reader->SetFileName(labelPath);
      reader->SetImageIO(CreateReadIO(labelPath));
      reader->Update();
      labels = reader->GetOutput();
    }
    catch (const itk::ExceptionObject & e)
    {
      throw Failure("cannot read --labels '" + a.Get("--labels") + "': " + Describe(e));
    }
    if (labels->GetLargestPossibleRegion().GetSize() != image->GetLargestPossibleRegion().GetSize())
    {
      std::ostringstream os;
      os << "--labels size " << labels->GetLargestPossibleRegion().GetSize() << " differs from the input's "
         << image->GetLargestPossibleRegion().GetSize();
      throw Failure(os.str());
    }
  }
  // Boundary voxels: a face neighbour with another label.
  const auto size = labels->GetLargestPossibleRegion().GetSize();
  const size_t n = labels->GetLargestPossibleRegion().GetNumberOfPixels();
  std::vector<uint8_t> boundary(n, 0);
  const unsigned char * lab = labels->GetBufferPointer();
  const long sx = long(size[0]), sy = long(size[1]), sz = long(size[2]);
  size_t boundaryCount = 0;
  for (long z = 0; z < sz; ++z)
  {
    for (long y = 0; y < sy; ++y)
    {
      for (long x = 0; x < sx; ++x)
      {
        const size_t i = size_t((z * sy + y) * sx + x);
        const long offsets[6][3] = { { -1, 0, 0 }, { 1, 0, 0 }, { 0, -1, 0 }, { 0, 1, 0 }, { 0, 0, -1 }, { 0, 0, 1 } };
        for (const auto & o : offsets)
        {
          const long X = x + o[0], Y = y + o[1], Z = z + o[2];
          if (X >= 0 && Y >= 0 && Z >= 0 && X < sx && Y < sy && Z < sz && lab[size_t((Z * sy + Y) * sx + X)] != lab[i])
          {
            boundary[i] = 1;
          }
        }
        boundaryCount += boundary[i];
      }
    }
  }
  if (boundaryCount == 0 || boundaryCount == n)
  {
    throw Failure("the labels have no boundary to score against");
  }
  struct Row
  {
    std::string tf;
    double precision, recall, f1, threshold, contrast;
  };
  std::vector<Row> rows;
  for (const auto & tf : R::TransferFunctionNames())
  {
    R::OpacityOptions o;
    o.scale = R::DefaultScale(tf);
    o.suppressBackground = false;
    const auto opacity = R::TransferFunctionOpacity(image, tf, o);
    const float * op = opacity->GetBufferPointer();
    // Counts per threshold bin: opacity >= t / 100.
    std::vector<size_t> hitsAbove(101, 0), allAbove(101, 0);
    double sumB = 0, sumI = 0;
    for (size_t i = 0; i < n; ++i)
    {
      const int bin = std::min(100, std::max(0, int(std::floor(double(op[i]) * 100.0))));
      ++allAbove[bin];
      hitsAbove[bin] += boundary[i];
      (boundary[i] ? sumB : sumI) += op[i];
    }
    for (int b = 99; b >= 0; --b) // cumulative from the top
    {
      allAbove[b] += allAbove[b + 1];
      hitsAbove[b] += hitsAbove[b + 1];
    }
    Row best{ tf, 0, 0, 0, 0, sumB / double(boundaryCount) - sumI / double(n - boundaryCount) };
    for (int b = 1; b <= 100; ++b)
    {
      if (allAbove[b] == 0)
      {
        continue;
      }
      const double precision = double(hitsAbove[b]) / double(allAbove[b]);
      const double recall = double(hitsAbove[b]) / double(boundaryCount);
      const double f1 = precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;
      if (f1 > best.f1)
      {
        best.precision = precision;
        best.recall = recall;
        best.f1 = f1;
        best.threshold = b / 100.0;
      }
    }
    rows.push_back(best);
  }
  std::sort(rows.begin(), rows.end(), [](const Row & x, const Row & y) { return x.f1 > y.f1; });
  std::ostringstream table, csv;
  table << "transfer function  precision  recall     F1  threshold  contrast\n";
  csv << "transfer_function,precision,recall,f1,threshold,contrast\n";
  for (const auto & r : rows)
  {
    char line[256];
    std::snprintf(line,
                  sizeof(line),
                  "%-17s  %9.3f  %6.3f  %5.3f  %9.2f  %8.3f\n",
                  r.tf.c_str(),
                  r.precision,
                  r.recall,
                  r.f1,
                  r.threshold,
                  r.contrast);
    table << line;
    csv << r.tf << "," << r.precision << "," << r.recall << "," << r.f1 << "," << r.threshold << "," << r.contrast
        << "\n";
  }
  std::cout << table.str();
  if (a.Has("--csv"))
  {
    Arguments c;
    c.values["-o"].push_back(a.Get("--csv"));
    const std::string path = OutputPath(c, a.positional.empty() ? "" : a.positional[0]);
    try
    {
      ColorVolumeIO::WriteTextAtomically(csv.str(), path);
    }
    catch (const std::exception &)
    {
      throw Failure("cannot write --csv '" + path + "'");
    }
  }
  return 0;
}
} // namespace

#ifndef COLORVOL_MAIN
#  define COLORVOL_MAIN main // the fuzzers call the tool as a function
#endif
int
COLORVOL_MAIN(int argc, char * argv[])
{
  // OpenImageIO serves the formats ITK's own IOs lack (OpenEXR, ...).
  itk::OpenImageIOImageIOFactory::RegisterOneFactory();
  UseOpenImageIOForPNGAndJPEG();
#ifndef COLORVOL_NO_SIGNAL_HANDLERS // the fuzzers keep libFuzzer's
  ColorVolumeIO::RemoveTemporaryFilesOnSignals();
#endif
  const std::string command = argc > 1 ? argv[1] : "";
  try
  {
    if (command == "render")
    {
      return Render(argc, argv);
    }
    if (command == "opacity")
    {
      return Opacity(argc, argv);
    }
    if (command == "phantom")
    {
      return Phantom(argc, argv);
    }
    if (command == "figures")
    {
      return Figures(argc, argv);
    }
    if (command == "rank-tf")
    {
      return RankTF(argc, argv);
    }
    if (command == "help" || command == "--help" || command == "-h")
    {
      const std::string what = argc > 2 ? argv[2] : "";
      std::cout << (what == "render"    ? std::string(RenderHelp) + InputHelp
                    : what == "opacity" ? std::string(OpacityHelp) + InputHelp
                    : what == "phantom" ? std::string(PhantomHelp)
                    : what == "rank-tf" ? std::string(RankHelp)
                    : what == "figures" ? std::string(FiguresHelp) + InputHelp
                                        : std::string(MainHelp));
      return 0;
    }
    std::cerr << "colorvol: " << (command.empty() ? "no command" : "unknown command '" + command + "'")
              << "; see colorvol --help\n";
    return 2;
  }
  catch (const UsageError & e)
  {
    std::cerr << "colorvol " << command << ": " << e.what() << "; see colorvol " << command << " --help\n";
    return 2;
  }
  catch (const Failure & e)
  {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    std::cerr << "colorvol " << command << ": " << what << "\n";
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << "colorvol " << command << ": " << e.what() << "\n";
    return 1;
  }
}
