/*=========================================================================
 *
 *  colorvol: reading the input volume (a file or a slice stack) with the input options, and the
 *  opacity options every command shares.
 *
 *=========================================================================*/
#include "colorvolInput.h"
#include "colorvolOutput.h"

#include "itkBorderColorCalculator.h"
#include "itkEmbeddingMediumCalculator.h"
#include "itkForegroundRegionCalculator.h"
#include "itkExtractImageFilter.h"
#include "itkImageFileChecks.h"
#include "itkImageFileReader.h"
#include "itkPhotographicOpacityImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkQuietStandardError.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkSliceStackImageReader.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <sys/stat.h>

namespace colorvol
{
const char * const InputHelp =
  R"(IN is a volume file, a slice stack (folder, glob or printf pattern) or phantom:WxHxD, the
procedural phantom of colorvol phantom (seed 1), generated in memory (only --slices' slices).

input options:
  --spacing SX,SY,SZ       voxel spacing in mm (overrides the file's)
  --direction DX,DY,DZ     axis signs: +1 or -1 per axis, so that physical space is LPS (the
                           Visible Human stacks: columns to the left, rows to anterior, slice
                           numbers to inferior: --direction 1,-1,-1). Default 1,1,1
  --region X,Y,W,H         in-plane sub-volume; --region center:WxH for a centred one; --region
                           auto for the box around the specimen (with a --background medium
                           model) or around everything that is not the --background color
  --slices A-B             slice numbers A to B (stacks: the numbers in the file names; volumes: z)
  --background B           medium (the default): the embedding medium found in the data (gel
                           with its streaks and shadows inside the frame, a replaced white
                           background: a few L*u*v* clusters with their own spread; nothing when
                           there is none) becomes transparent, and says in one line what it
                           found (unless --quiet); sample:X,Y,W,H: the medium fitted to that
                           in-plane box; or a color: white, blue, auto (the mean of the slices'
                           borders) or R,G,B, within --background-tolerance dE*uv (default 12);
                           or none
  --specimen auto|on|off   with a medium: the opacity outside the specimen (the tissue connected
                           inside the medium) is zero, so that the frame, cards, labels and
                           markers are transparent. The mask is held whole (1 byte per voxel):
                           auto (the default) computes it unless the volume is read brick by
                           brick and the mask would take over an eighth of --memory-budget
)";

namespace
{
/** --spacing as the image's spacing (given). */
RGBImage::SpacingType
Spacing(const InputOptions & o)
{
  RGBImage::SpacingType spacing;
  for (unsigned int k = 0; k < 3; ++k)
  {
    spacing[k] = o.spacing[k];
  }
  return spacing;
}

/** --direction's axis signs as the image's direction (given). */
RGBImage::DirectionType
Direction(const InputOptions & o)
{
  RGBImage::DirectionType d;
  d.SetIdentity();
  for (unsigned int k = 0; k < 3; ++k)
  {
    d(k, k) = o.direction[k];
  }
  return d;
}

bool
IsFile(const std::string & path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

RGBImage::Pointer
ReadStack(const std::string & in, const InputOptions & o)
{
  auto reader = itk::SliceStackImageReader<RGBImage>::New();
  reader->SetPattern(in);
  if (o.useSlices)
  {
    reader->SetSliceRange(o.sliceFirst, o.sliceLast);
  }
  if (JobProgress * job = JobProgress::Current())
  {
    job->Observe(reader, "reading");
  }
  const itk::QuietStandardError quiet;
  reader->Update();
  return reader->GetOutput();
}

/** phantom:WxHxD: the photographic phantom's pipeline (not updated): its --slices, and of them
 * the in-plane --region X,Y,W,H when \a inPlane. */
StreamedInput
PhantomPipeline(const std::string & in, const InputOptions & o, bool inPlane)
{
  const std::string spec = in.substr(std::string("phantom:").size());
  unsigned long size[3] = { 0, 0, 0 };
  char x1 = 0, x2 = 0, extra = 0;
  std::istringstream parse(spec);
  parse >> size[0] >> x1 >> size[1] >> x2 >> size[2];
  const bool read =
    !parse.fail() && x1 == 'x' && x2 == 'x' && !(parse >> extra) && spec.find_first_of("+-") == std::string::npos;
  for (unsigned int k = 0; k < 3; ++k)
  {
    if (!read || size[k] < 1 || size[k] > 100000)
    {
      throw UsageError("phantom:WxHxD expects three whole numbers in 1..100000, got '" + in + "'");
    }
  }
  using Source = itk::PhotographicPhantomImageSource<RGBImage>;
  auto source = Source::New();
  source->SetSize({ { size[0], size[1], size[2] } });
  if (!o.spacing.empty())
  {
    source->SetSpacing(Spacing(o));
  }
  RGBImage::RegionType region({ { 0, 0, 0 } }, { { size[0], size[1], size[2] } });
  const RGBImage::RegionType whole = region;
  if (o.useSlices)
  {
    if (o.sliceFirst < 0 || o.sliceLast >= static_cast<long>(size[2]))
    {
      throw Failure("--slices " + std::to_string(o.sliceFirst) + "-" + std::to_string(o.sliceLast) +
                    " is outside the phantom's " + std::to_string(size[2]) + " slices");
    }
    region.SetIndex(2, o.sliceFirst);
    region.SetSize(2, static_cast<itk::SizeValueType>(o.sliceLast - o.sliceFirst + 1));
  }
  if (inPlane && !o.region.empty() && o.region != "auto")
  {
    const RGBImage::RegionType plane = InPlaneRegion(o.region, region);
    for (unsigned int k = 0; k < 2; ++k)
    {
      region.SetIndex(k, plane.GetIndex(k));
      region.SetSize(k, plane.GetSize(k));
    }
  }
  StreamedInput streamed;
  if (region == whole || !inPlane)
  {
    // The sub-volume whole (RegionOfInterestImageFilter asks its input for all of it, and its
    // output starts at index 0, as files read do).
    auto roi = itk::RegionOfInterestImageFilter<RGBImage, RGBImage>::New();
    roi->SetInput(source->GetOutput());
    roi->SetRegionOfInterest(region);
    streamed.image = roi->GetOutput();
    streamed.pipeline = { source.GetPointer(), roi.GetPointer() };
    if (inPlane)
    {
      streamed.image = source->GetOutput(); // the whole phantom: the source itself
      streamed.pipeline = { source.GetPointer() };
    }
    return streamed;
  }
  // A sub-volume streamed: ExtractImageFilter asks its input only for what is asked of it (its
  // output keeps the input's index and origin: the same voxels in physical space).
  auto extract = itk::ExtractImageFilter<RGBImage, RGBImage>::New();
  extract->SetInput(source->GetOutput());
  extract->SetExtractionRegion(region);
  extract->SetDirectionCollapseToSubmatrix();
  streamed.image = extract->GetOutput();
  streamed.pipeline = { source.GetPointer(), extract.GetPointer() };
  return streamed;
}

/** phantom:WxHxD generated in memory; with --slices, only those. */
RGBImage::Pointer
ReadPhantom(const std::string & in, const InputOptions & o)
{
  const StreamedInput streamed = PhantomPipeline(in, o, false);
  RGBImage::Pointer out = streamed.image;
  out->UpdateOutputInformation();
  CheckVoxelBudget(double(out->GetLargestPossibleRegion().GetNumberOfPixels()), in);
  out->Update();
  out->DisconnectPipeline();
  return out;
}

RGBImage::Pointer
ReadVolume(const std::string & in, const InputOptions & o)
{
  if (!IsFile(in))
  {
    struct stat st;
    throw Failure(
      "input '" + in + "' " +
      (::stat(in.c_str(), &st) == 0 ? "is not a regular file (a device, pipe or socket)" : "does not exist"));
  }
  itk::ImageFileChecks::ReadHeader(in);
  auto reader = itk::ImageFileReader<RGBImage>::New();
  reader->SetFileName(in);
  const auto io = itk::ImageFileChecks::CreateEightBitReadIO(in);
  reader->SetImageIO(io);
  if (JobProgress * job = JobProgress::Current())
  {
    job->Observe(reader, "reading");
  }
  {
    const itk::QuietStandardError quiet;
    reader->Update();
  }
  if (const auto nonFinite = static_cast<itk::EightBitImageIO *>(io.GetPointer())->GetNumberOfNonFiniteComponents())
  {
    std::cerr << "colorvol: warning: '" << in << "' holds " << nonFinite
              << " NaN or infinite components, read as 0 (NaN, -inf) or 255 (+inf)\n";
  }
  RGBImage::Pointer image = reader->GetOutput();
  if (o.useSlices)
  {
    auto region = image->GetLargestPossibleRegion();
    if (o.sliceFirst < region.GetIndex(2) || o.sliceLast >= region.GetIndex(2) + static_cast<long>(region.GetSize(2)))
    {
      throw Failure("--slices " + std::to_string(o.sliceFirst) + "-" + std::to_string(o.sliceLast) +
                    " is outside the volume's " + std::to_string(region.GetSize(2)) + " slices");
    }
    region.SetIndex(2, o.sliceFirst);
    region.SetSize(2, static_cast<itk::SizeValueType>(o.sliceLast - o.sliceFirst + 1));
    image = Extract(image, region);
  }
  return image;
}


/** --background: the color and whether to suppress it (for a medium model, the border's color:
 * --region auto's box). */
itk::RGBPixel<unsigned char>
BackgroundColor(const std::string & text, const RGBImage * image, bool & suppress)
{
  suppress = true;
  if (text == "none")
  {
    suppress = false;
    return itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255));
  }
  if (text.empty() || text == "auto" || NamesMediumModel(text))
  {
    auto border = itk::BorderColorCalculator<RGBImage>::New();
    border->SetImage(image);
    border->Compute();
    return border->GetBorderColor();
  }
  if (text == "white")
  {
    return itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255));
  }
  if (text == "blue")
  {
    return itk::PhotographicPhantomImageSource<RGBImage>::MediumColor();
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
} // namespace

/** --region X,Y,W,H or center:WxH. */
RGBImage::RegionType
InPlaneRegion(const std::string & r, const RGBImage::RegionType & region)
{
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
  RGBImage::RegionType wanted = region;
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
  return wanted;
}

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
    if (std::any_of(o.spacing.begin(), o.spacing.end(), [](double s) { return !(s > 0.0); }))
    {
      throw UsageError("--spacing expects positive numbers, got '" + a.Get("--spacing") + "'");
    }
  }
  if (a.Has("--direction"))
  {
    o.direction = Numbers("--direction", a.Get("--direction"), 3);
    if (std::any_of(o.direction.begin(), o.direction.end(), [](double d) { return d != 1.0 && d != -1.0; }))
    {
      throw UsageError("--direction expects three signs (1 or -1), got '" + a.Get("--direction") + "'");
    }
  }
  o.region = a.Get("--region");
  return o;
}

RGBImage::Pointer
Extract(const RGBImage * image, const RGBImage::RegionType & region)
{
  auto roi = itk::RegionOfInterestImageFilter<RGBImage, RGBImage>::New();
  roi->SetInput(image);
  roi->SetRegionOfInterest(region);
  roi->Update();
  RGBImage::Pointer out = roi->GetOutput();
  out->DisconnectPipeline();
  return out;
}

RGBImage::Pointer
ReadInput(const std::string & in, const InputOptions & o)
{
  RGBImage::Pointer image;
  try
  {
    image = in.rfind("phantom:", 0) == 0            ? ReadPhantom(in, o)
            : itk::SliceStackFileNames::IsStack(in) ? ReadStack(in, o)
                                                    : ReadVolume(in, o);
  }
  catch (const itk::ExceptionObject & e)
  {
    // The file checks name the file themselves; other errors (the readers') get it here.
    const std::string d = itk::ImageFileChecks::OneLine(e);
    throw Failure(itk::ImageFileChecks::IsCheckFailure(e) ? d : "cannot read '" + in + "': " + d);
  }
  image->DisconnectPipeline();
  if (!o.spacing.empty())
  {
    image->SetSpacing(Spacing(o));
  }
  if (!o.direction.empty())
  {
    image->SetDirection(Direction(o));
  }
  if (!o.region.empty() && o.region != "auto")
  {
    image = Extract(image, InPlaneRegion(o.region, image->GetLargestPossibleRegion()));
  }
  return image;
}

namespace
{
/** A slice stack as the slice reader's pipeline: its --slices, --spacing and --direction, and the
 * in-plane --region X,Y,W,H streamed through ExtractImageFilter (its output keeps the stack's
 * index: the same voxels in physical space). The reader keeps up to \a cacheBytes of decoded
 * slices, at most the stack. */
StreamedInput
StreamStack(const std::string & in, const InputOptions & o, itk::SizeValueType cacheBytes)
{
  using Reader = itk::SliceStackImageReader<RGBImage>;
  auto reader = Reader::New();
  reader->SetPattern(in);
  if (o.useSlices)
  {
    reader->SetSliceRange(o.sliceFirst, o.sliceLast);
  }
  if (!o.spacing.empty())
  {
    reader->SetOutputSpacing(Spacing(o));
  }
  if (!o.direction.empty())
  {
    reader->SetOutputDirection(Direction(o));
  }
  StreamedInput streamed;
  try
  {
    reader->UpdateOutputInformation();
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string d = itk::ImageFileChecks::OneLine(e);
    throw Failure(itk::ImageFileChecks::IsCheckFailure(e) ? d : "cannot read '" + in + "': " + d);
  }
  const RGBImage::RegionType whole = reader->GetOutput()->GetLargestPossibleRegion();
  streamed.sliceCacheBytes = std::min<itk::SizeValueType>(cacheBytes, Reader::CacheBytesOf(whole));
  reader->SetSliceCacheBytes(streamed.sliceCacheBytes);
  streamed.image = reader->GetOutput();
  streamed.pipeline = { reader.GetPointer() };
  if (!o.region.empty())
  {
    auto extract = itk::ExtractImageFilter<RGBImage, RGBImage>::New();
    extract->SetInput(reader->GetOutput());
    extract->SetExtractionRegion(InPlaneRegion(o.region, whole));
    extract->SetDirectionCollapseToSubmatrix();
    streamed.image = extract->GetOutput();
    streamed.pipeline.push_back(extract.GetPointer());
    streamed.image->UpdateOutputInformation();
  }
  return streamed;
}
} // namespace

StreamedInput
StreamInput(const Arguments & a, itk::SizeValueType memoryBudget)
{
  const std::string & in = a.positional[0];
  if (in.rfind("phantom:", 0) != 0 && a.Get("--region") != "auto" && itk::SliceStackFileNames::IsStack(in))
  {
    // Decoded slices take up to half the budget, so that bricks pulled from the stack decode
    // each slice once while the stack fits.
    return StreamStack(in, ReadInputOptions(a), memoryBudget / 2);
  }
  if (in.rfind("phantom:", 0) != 0 && IsFile(in) && itk::ImageFileChecks::ReadsRegions(in))
  {
    // An uncompressed MetaImage or raw NRRD as it is (no option that reshapes it): ITK's reader, streaming,
    // reads each region a consumer asks for (a brick) from the file, and no more.
    const InputOptions o = ReadInputOptions(a);
    if (o.useSlices || !o.spacing.empty() || !o.direction.empty() || !o.region.empty())
    {
      return {};
    }
    StreamedInput streamed;
    try
    {
      itk::ImageFileChecks::ReadHeader(in);
      auto reader = itk::ImageFileReader<RGBImage>::New();
      reader->SetFileName(in);
      reader->SetImageIO(itk::ImageFileChecks::CreateEightBitReadIO(in));
      reader->SetUseStreaming(true);
      streamed.image = reader->GetOutput();
      streamed.pipeline = { reader.GetPointer() };
      streamed.image->UpdateOutputInformation();
    }
    catch (const itk::ExceptionObject & e)
    {
      throw Failure(itk::ImageFileChecks::OneLine(e));
    }
    return streamed;
  }
  if (in.rfind("phantom:", 0) != 0 || a.Get("--region") == "auto" || a.Has("--direction"))
  {
    return {};
  }
  StreamedInput streamed = PhantomPipeline(in, ReadInputOptions(a), true);
  try
  {
    streamed.image->UpdateOutputInformation();
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure("cannot read '" + in + "': " + itk::ImageFileChecks::OneLine(e));
  }
  return streamed;
}

RGBImage::Pointer
ReadInputWithRegion(const Arguments & a, OpacitySettings * settings)
{
  auto image = ReadInput(a.positional[0], ReadInputOptions(a));
  const std::string background = a.Get("--background", "medium");
  if (a.Get("--region") == "auto" && NamesMediumModel(background))
  {
    // The medium and the specimen of the whole volume, once: the box is the specimen's.
    OpacitySettings whole = ReadOpacitySettings(a, image, true);
    const auto box = SpecimenBox(whole.specimen.GetPointer(), image->GetLargestPossibleRegion());
    image = Extract(image, box);
    whole.specimen = a.Get("--specimen", "auto") != "off" ? ExtractMask(whole.specimen.GetPointer(), box) : nullptr;
    if (settings)
    {
      *settings = whole;
    }
    return image;
  }
  if (a.Get("--region") == "auto")
  {
    bool suppress = true;
    auto foreground = itk::ForegroundRegionCalculator<RGBImage>::New();
    foreground->SetImage(image);
    foreground->SetBackgroundColor(BackgroundColor(background, image, suppress));
    foreground->Compute();
    image = Extract(image, foreground->GetRegion());
  }
  if (settings)
  {
    *settings = ReadOpacitySettings(a, image);
  }
  return image;
}

void
CheckVoxelBudget(double count, const std::string & what)
{
  try
  {
    itk::ImageFileChecks::CheckVoxelBudget(count, what);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
}

std::string
Name(TransferFunctionEnum tf)
{
  return itk::PhotographicTransferFunction::Name(tf);
}

OpacitySettings
ReadOpacitySettings(const Arguments & a,
                    const RGBImage * image,
                    bool forTheBox,
                    itk::SizeValueType maskBudget,
                    const OpacitySettings * sameMedium)
{
  OpacitySettings o;
  const std::string tf = a.Get("--tf", "luv-grad");
  if (!itk::PhotographicTransferFunction::FromName(tf, o.tf))
  {
    std::string list;
    for (const auto & n : itk::PhotographicTransferFunction::Names())
    {
      list += (list.empty() ? "" : ", ") + n;
    }
    throw UsageError("--tf expects one of " + list + ", got '" + tf + "'");
  }
  o.scale =
    a.Has("--scale") ? Number("--scale", a.Get("--scale")) : itk::PhotographicTransferFunction::DefaultScale(o.tf);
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
  const std::string background = a.Get("--background", "medium");
  CheckSpecimenOptions(a);
  if (sameMedium && NamesMediumModel(background))
  {
    o.background = sameMedium->background;
    o.suppressBackground = sameMedium->suppressBackground;
    o.medium = sameMedium->medium;
    o.mediumFinding = sameMedium->mediumFinding;
    o.specimen = sameMedium->specimen;
    return o;
  }
  o.background = BackgroundColor(background, image, o.suppressBackground);
  if (NamesMediumModel(background))
  {
    FindMediumModel(a, image, background, o);
    AddSpecimenMask(a, image, forTheBox, maskBudget, o);
  }
  return o;
}

itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>::Pointer
MakeOpacityFilter(const RGBImage * image, const OpacitySettings & settings)
{
  auto filter = itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>::New();
  filter->SetInput(image);
  filter->SetTransferFunction(settings.tf);
  filter->SetScale(settings.scale);
  filter->SetExponent(settings.exponent);
  filter->SetSuppressBackground(settings.suppressBackground);
  filter->SetBackgroundRGB(settings.background);
  filter->SetBackgroundTolerance(settings.backgroundTolerance);
  filter->SetMediumModel(settings.medium);
  return filter;
}

FloatImage::Pointer
ComputeOpacity(const RGBImage * image, const OpacitySettings & settings, GradientImage::Pointer * gradient)
{
  auto filter = MakeOpacityFilter(image, settings);
  filter->SetProduceGradient(gradient != nullptr && itk::PhotographicTransferFunction::UsesGradient(settings.tf));
  if (JobProgress * job = JobProgress::Current())
  {
    job->Observe(filter, "opacity");
  }
  const auto masked = MaskedOpacity(filter, settings);
  masked->Update();
  FloatImage::Pointer out = masked->GetOutput();
  out->DisconnectPipeline();
  if (gradient && filter->GetProduceGradient())
  {
    *gradient = filter->GetGradientOutput();
    (*gradient)->DisconnectPipeline();
  }
  return out;
}
} // namespace colorvol
