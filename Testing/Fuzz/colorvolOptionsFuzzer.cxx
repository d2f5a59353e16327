/*=========================================================================
 *
 *  Fuzz target: the tool's parsers, in process (no command run, no volume made), fast enough for
 *  millions of executions. The first byte picks the parser; the rest is its text, one argument or
 *  spec per line:
 *
 *  0  colorvol render's command line (the options, then the input options, the camera, the
 *     cut-aways, the bricking and the opacity options onto a ray caster of a 4^3 volume, whose
 *     output information is then computed: every parameter check runs)
 *  1  a slice pattern (folder, glob or printf pattern, under a folder of three slice names) and
 *     the file-name numbering (SliceStackFileNames: SeriesFormat, SliceNumber, IsSliceFile)
 *  2  --region, --crop and --clip specs and the number parsers (InPlaneRegion, Indices, Numbers,
 *     ByteSize, OnOff)
 *  3  a MetaImage or NRRD header (ImageFileChecks::ReadHeader through MetaImageIO or
 *     StreamingNrrdImageIO; of a small one, half is read, streamed where it streams, 8-bit)
 *  4  a phantom:WxHxD input with input options (StreamInput; a small one is generated)
 *
 *  Promises checked on every input: each parser returns or throws a UsageError, a Failure or an
 *  itk::ExceptionObject with a non-empty one-line message (nothing else: no std::out_of_range,
 *  no bad_alloc, no crash), and what it returns is within what it promises (a region inside the
 *  slices, indices within +-1e9, finite numbers, a format with one integer conversion).
 *
 *=========================================================================*/
#include "ColorVolumeFuzzCommon.h"

#include "colorvolArguments.h"
#include "colorvolInput.h"
#include "colorvolRenderOptions.h"

#include "itkEightBitImageIO.h"
#include "itkImageFileChecks.h"
#include "itkImageFileReader.h"
#include "itkMetaImageIO.h"
#include "itkSliceStackFileNames.h"
#include "itkStreamingNrrdImageIO.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <sstream>

namespace
{
using colorvol::Arguments;
using colorvol::RGBImage;

std::vector<std::string>
Lines(const uint8_t * data, size_t size, size_t most = 24)
{
  std::vector<std::string> lines;
  std::string line;
  for (size_t i = 0; i < size && lines.size() < most; ++i)
  {
    if (data[i] == '\n')
    {
      lines.push_back(line);
      line.clear();
    }
    else if (line.size() < 200)
    {
      line += char(data[i]);
    }
  }
  if (!line.empty() && lines.size() < most)
  {
    lines.push_back(line);
  }
  return lines;
}

void
RequireOneLine(const std::string & message, const std::string & where)
{
  ColorVolumeFuzz::Require(!message.empty(), where + ": the message is not empty");
  ColorVolumeFuzz::Require(message.find('\n') == std::string::npos, where + ": the message is one line: " + message);
}

/** Runs \a f; returns whether it returned; a UsageError, Failure or ExceptionObject must say why
 * in one line; any other exception breaks the promise. */
bool
Try(const std::string & where, const std::function<void()> & f)
{
  try
  {
    f();
    return true;
  }
  catch (const colorvol::UsageError & e)
  {
    RequireOneLine(e.what(), where);
  }
  catch (const colorvol::Failure & e)
  {
    RequireOneLine(e.what(), where);
  }
  catch (const itk::ExceptionObject & e)
  {
    RequireOneLine(itk::ImageFileChecks::OneLine(e), where);
  }
  catch (const std::exception & e)
  {
    ColorVolumeFuzz::Require(false, where + ": an unexpected " + typeid(e).name() + ": " + e.what());
  }
  return false;
}

/** \a args as colorvol render's command line (argv[0] "colorvol", argv[1] "render"). */
bool
ParseRender(std::vector<std::string> args, Arguments & a)
{
  args.insert(args.begin(), { "colorvol", "render" });
  std::vector<char *> argv;
  for (auto & s : args)
  {
    argv.push_back(&s[0]);
  }
  argv.push_back(nullptr);
  return Try("parse", [&] {
    std::vector<std::string> flags = colorvol::RenderFlags;
    std::vector<std::string> options = colorvol::RenderOptions;
    options.insert(options.end(),
                   { "--spacing", "--direction", "--region", "--slices", "--background", "--background-tolerance" });
    a = colorvol::Parse(int(args.size()), argv.data(), 2, options, flags);
  });
}

const RGBImage *
TinyVolume()
{
  static const RGBImage::Pointer image = [] {
    auto i = RGBImage::New();
    i->SetRegions(itk::Size<3>{ { 4, 4, 4 } });
    i->Allocate();
    itk::RGBPixel<unsigned char> p;
    for (unsigned int k = 0; k < 64; ++k)
    {
      p[0] = static_cast<unsigned char>(k * 4), p[1] = static_cast<unsigned char>(255 - k), p[2] = 90;
      i->GetBufferPointer()[k] = p;
    }
    return i;
  }();
  return image;
}

void
RenderOptions(const std::vector<std::string> & lines)
{
  Arguments a;
  if (!ParseRender(lines, a))
  {
    return;
  }
  Try("input options", [&] { colorvol::ReadInputOptions(a); });
  colorvol::OpacitySettings settings;
  const bool opacityOk = Try("opacity options", [&] { settings = colorvol::ReadOpacitySettings(a, TinyVolume()); });
  if (opacityOk)
  {
    ColorVolumeFuzz::Require(std::isfinite(settings.scale) && std::isfinite(settings.exponent) &&
                               std::isfinite(settings.backgroundTolerance),
                             "the opacity settings are finite");
  }
  auto caster = colorvol::RenderCaster::New();
  auto opacity = colorvol::FloatImage::New();
  opacity->SetRegions(TinyVolume()->GetLargestPossibleRegion());
  opacity->Allocate(true);
  caster->SetColorImage(TinyVolume());
  caster->SetOpacityImage(opacity);
  if (Try("bricking", [&] { colorvol::SetBricking(a, caster.GetPointer()); }) &&
      Try("camera", [&] { colorvol::SetCamera(a, caster.GetPointer()); }) &&
      Try("cut-aways", [&] { colorvol::SetCutAways(a, caster.GetPointer()); }))
  {
    Try("caster", [&] { caster->UpdateOutputInformation(); });
  }
}

void
SlicePattern(const std::vector<std::string> & lines)
{
  static const std::string folder = [] {
    const std::string f = ColorVolumeFuzz::ScratchFolder() + "/slices";
    ::mkdir(f.c_str(), 0755);
    for (const char * name : { "/s001.png", "/s002.png", "/s010.tif" })
    {
      ColorVolumeFuzz::WriteFile(f + name, reinterpret_cast<const uint8_t *>("x"), 1);
    }
    return f;
  }();
  for (const std::string & text : lines)
  {
    (void)itk::SliceStackFileNames::SliceNumber(text);
    (void)itk::SliceStackFileNames::IsSliceFile(text);
    auto names = itk::SliceStackFileNames::New();
    names->SetPattern(folder + "/" + text);
    names->SetSliceRange(0, 12); // a printf pattern checks these names only
    Try("slice files", [&] { (void)names->GetFileNames(); });
    if (text.find('%') != std::string::npos)
    {
      std::string format;
      if (Try("series format", [&] { format = names->SeriesFormat(); }))
      {
        // As NumericSeriesFileNames uses it: one unsigned long.
        char buffer[512];
        const int n = std::snprintf(buffer, sizeof(buffer), format.c_str(), 4294967295ul);
        ColorVolumeFuzz::Require(n >= 0, "the checked format formats a number");
      }
    }
  }
}

void
Specs(const std::vector<std::string> & lines)
{
  RGBImage::RegionType slices({ { 0, 0, 5 } }, { { 100, 80, 10 } });
  for (size_t i = 0; i < lines.size(); ++i)
  {
    const std::string & text = lines[i];
    switch (i % 6)
    {
      case 0: {
        RGBImage::RegionType r;
        if (Try("--region", [&] { r = colorvol::InPlaneRegion(text, slices); }))
        {
          ColorVolumeFuzz::Require(slices.IsInside(r) && r.GetNumberOfPixels() > 0, "--region is inside the slices");
          ColorVolumeFuzz::Require(r.GetIndex(2) == 5 && r.GetSize(2) == 10, "--region keeps every slice");
        }
        break;
      }
      case 1: {
        std::vector<long> c;
        if (Try("--crop", [&] { c = colorvol::Indices("--crop", text, 6); }))
        {
          for (long v : c)
          {
            ColorVolumeFuzz::Require(v >= -1000000000L && v <= 1000000000L, "indices are within 1e9");
          }
        }
        break;
      }
      case 2: {
        std::vector<double> c;
        if (Try("--clip", [&] { c = colorvol::Numbers("--clip", text, 6); }))
        {
          ColorVolumeFuzz::Require(c.size() == 6, "six numbers");
          for (double v : c)
          {
            ColorVolumeFuzz::Require(std::isfinite(v), "numbers are finite");
          }
        }
        break;
      }
      case 3:
        Try("--memory-budget", [&] { (void)colorvol::ByteSize("--memory-budget", text); });
        break;
      case 4:
        Try("--shading", [&] { (void)colorvol::OnOff("--shading", text); });
        break;
      default: {
        double v = 0;
        if (Try("--zoom", [&] { v = colorvol::Number("--zoom", text); }))
        {
          ColorVolumeFuzz::Require(std::isfinite(v), "a number is finite");
        }
      }
    }
  }
}

void
ImageHeader(const uint8_t * data, size_t size)
{
  // A NRRD header (the text starts with NRRD) or a MetaImage one, read through its own IO (no
  // factory probing: the project's checks and layout parsers are the target).
  const bool nrrd = size >= 4 && std::memcmp(data, "NRRD", 4) == 0;
  const std::string path = ColorVolumeFuzz::ScratchFolder() + (nrrd ? "/header.nrrd" : "/header.mha");
  ColorVolumeFuzz::WriteFile(path, data, size);
  const bool regions = itk::ImageFileChecks::ReadsRegions(path);
  itk::ImageIOBase::Pointer io;
  if (!Try("image header", [&] {
        io = itk::ImageFileChecks::ReadHeader(path,
                                              nrrd ? itk::ImageIOBase::Pointer(itk::StreamingNrrdImageIO::New())
                                                   : itk::ImageIOBase::Pointer(itk::MetaImageIO::New()));
      }))
  {
    return;
  }
  if (io->GetImageSizeInBytes() <= (1u << 20) && io->GetNumberOfDimensions() >= 2 && io->GetNumberOfDimensions() <= 3)
  {
    // A region of it, streamed where ReadsRegions says so, into 8-bit RGB.
    Try("image read", [&] {
      auto eightBit = itk::EightBitImageIO::New();
      eightBit->SetInnerIO(io);
      auto reader = itk::ImageFileReader<RGBImage>::New();
      reader->SetFileName(path);
      reader->SetImageIO(eightBit);
      reader->SetUseStreaming(regions);
      reader->UpdateOutputInformation();
      RGBImage::RegionType region = reader->GetOutput()->GetLargestPossibleRegion();
      region.SetIndex(0, region.GetIndex(0) + long(region.GetSize(0) / 2));
      region.SetSize(0, region.GetSize(0) - region.GetSize(0) / 2);
      reader->GetOutput()->SetRequestedRegion(region);
      reader->Update();
    });
  }
}

void
Phantom(const std::vector<std::string> & lines)
{
  if (lines.empty())
  {
    return;
  }
  std::vector<std::string> args(lines.begin() + 1, lines.end());
  args.insert(args.begin(), "phantom:" + lines[0]);
  Arguments a;
  if (!ParseRender(args, a))
  {
    return;
  }
  colorvol::StreamedInput s;
  if (!Try("phantom input", [&] { s = colorvol::StreamInput(a, itk::SizeValueType(64) << 20); }) || !s.image)
  {
    return;
  }
  const auto region = s.image->GetLargestPossibleRegion();
  ColorVolumeFuzz::Require(region.GetNumberOfPixels() > 0, "the phantom has voxels");
  for (unsigned int k = 0; k < 3; ++k)
  {
    ColorVolumeFuzz::Require(std::isfinite(s.image->GetSpacing()[k]) && s.image->GetSpacing()[k] > 0,
                             "the phantom's spacing is positive");
  }
  if (region.GetNumberOfPixels() <= 4096)
  {
    Try("phantom voxels", [&] { s.image->Update(); });
  }
}
} // namespace

extern "C" int
LLVMFuzzerInitialize(int *, char ***)
{
  ColorVolumeFuzz::Initialize();
  return 0;
}

extern "C" int
LLVMFuzzerTestOneInput(const uint8_t * data, size_t size)
{
  if (size < 1 || size > 4096)
  {
    return 0;
  }
  // At most 24 arguments, 8 specs or 4 slice patterns (each pattern lists a folder).
  const auto lines = Lines(data + 1, size - 1, data[0] % 5 == 1 ? 4 : data[0] % 5 == 2 ? 8 : 24);
  switch (data[0] % 5)
  {
    case 0:
      RenderOptions(lines);
      break;
    case 1:
      SlicePattern(lines);
      break;
    case 2:
      Specs(lines);
      break;
    case 3:
      ImageHeader(data + 1, size - 1);
      break;
    default:
      Phantom(lines);
  }
  return 0;
}
