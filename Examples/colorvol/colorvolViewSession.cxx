/*=========================================================================
 *
 *  colorvol view: the rendering session behind the page.
 *
 *=========================================================================*/
#include "colorvolViewSession.h"
#include "colorvolCommands.h"

#include "itkCommand.h"
#include "itkImageFileChecks.h"
#include "itkPhotographicTransferFunction.h"
#include "itkRenderingFileWriter.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <unistd.h>
#if defined(__GLIBC__)
#  include <malloc.h>
#endif

namespace colorvol
{
namespace
{
/** The page's parameters: colorvol render's options without their dashes (perspective takes
 * on|off); clip may come up to six times, the others once. */
const std::vector<std::string> PageParameters = { "tf",
                                                  "scale",
                                                  "exponent",
                                                  "background",
                                                  "background-tolerance",
                                                  "view",
                                                  "up",
                                                  "size",
                                                  "zoom",
                                                  "perspective",
                                                  "view-angle",
                                                  "camera-distance",
                                                  "sample-distance",
                                                  "shading",
                                                  "shadows",
                                                  "oblique-parts",
                                                  "face-pieces",
                                                  "crop",
                                                  "clip" };

/** The options of colorvol view's command line passed on to the render command line. */
const std::vector<std::string> PassedOptions = { "--spacing",  "--direction",     "--region",    "--slices",
                                                 "--specimen", "--memory-budget", "--brick-size" };

/** A value the page may send: short, and only the characters numbers, names and lists use. */
void
CheckValue(const std::string & name, const std::string & value)
{
  const bool plain = std::all_of(value.begin(), value.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == ',' || c == ':' || c == '+' || c == '-' ||
           c == '_';
  });
  if (value.empty() || value.size() > 160 || !plain)
  {
    throw BadRequest("parameter '" + name + "' has a bad value (1-160 letters, digits and .,:+-_)");
  }
}

/** \a text quoted for a POSIX shell when it needs to be. */
std::string
ShellQuoted(const std::string & text)
{
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::string("_-+=.,:/@%").find(c) != std::string::npos;
  });
  if (plain)
  {
    return text;
  }
  std::string quoted = "'";
  for (const char c : text)
  {
    quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  }
  return quoted + "'";
}

/** The input as colorvol render reads it from any folder: a relative path made absolute. */
std::string
AbsoluteInput(const std::string & in)
{
  if (in.empty() || in.rfind("phantom:", 0) == 0)
  {
    return in;
  }
  if (char * real = ::realpath(in.c_str(), nullptr)) // a file or folder
  {
    const std::string path = real;
    std::free(real);
    return path;
  }
  if (in[0] == '/')
  {
    return in;
  }
  std::vector<char> cwd(4096);
  if (!::getcwd(cwd.data(), cwd.size()))
  {
    return in;
  }
  std::string rel = in;
  while (rel.rfind("./", 0) == 0)
  {
    rel = rel.substr(2);
  }
  return std::string(cwd.data()) + "/" + rel;
}

std::string
Json(const std::string & text)
{
  std::string out = "\"";
  for (const char c : text)
  {
    if (c == '"' || c == '\\')
    {
      out += '\\';
      out += c;
    }
    else if (static_cast<unsigned char>(c) < 0x20)
    {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out += buf;
    }
    else
    {
      out += c;
    }
  }
  return out + "\"";
}

template <typename T>
std::string
JsonArray(const T & values, unsigned int n)
{
  std::ostringstream os;
  os.precision(17);
  os << "[";
  for (unsigned int k = 0; k < n; ++k)
  {
    os << (k ? "," : "") << values[k];
  }
  os << "]";
  return os.str();
}

/** The bins of \a opacity over \a region into \a bins (64 over (0, 1]) and \a zero. */
void
CountOpacity(const FloatImage * opacity,
             const FloatImage::RegionType & region,
             std::vector<double> & bins,
             double & zero)
{
  itk::ImageRegionConstIterator<FloatImage> it(opacity, region);
  for (; !it.IsAtEnd(); ++it)
  {
    const float o = it.Get();
    if (!(o > 0.0f))
    {
      zero += 1.0;
      continue;
    }
    bins[std::min<size_t>(bins.size() - 1, size_t(double(o) * double(bins.size())))] += 1.0;
  }
}
} // namespace

ViewSession::ViewSession(const Arguments & a, double maxPixels)
  : m_Input(AbsoluteInput(a.positional.at(0))), m_First(a), m_MaxPixels(maxPixels)
{
  for (const auto & name : PassedOptions)
  {
    if (a.Has(name))
    {
      m_InputOptions.push_back(name);
      m_InputOptions.push_back(a.Get(name));
    }
  }
  m_Job = std::make_unique<RenderJob>(a);
  m_Job->SetView(a);
}

std::vector<std::string>
ViewSession::CommandArguments(const ViewParameters & p) const
{
  for (const auto & kv : p)
  {
    if (std::find(PageParameters.begin(), PageParameters.end(), kv.first) == PageParameters.end())
    {
      throw BadRequest("unknown parameter '" + kv.first.substr(0, 40) + "'");
    }
    CheckValue(kv.first, kv.second);
    if (p.count(kv.first) > (kv.first == "clip" ? 6u : 1u))
    {
      throw BadRequest("parameter '" + kv.first + "' given " + std::to_string(p.count(kv.first)) + " times");
    }
  }
  std::vector<std::string> args = { "colorvol", "render", m_Input };
  args.insert(args.end(), m_InputOptions.begin(), m_InputOptions.end());
  args.push_back("-o");
  args.push_back("colorvol-view.png");
  for (const auto & name : PageParameters)
  {
    const auto range = p.equal_range(name);
    for (auto it = range.first; it != range.second; ++it)
    {
      if (name == "perspective")
      {
        if (OnOff("perspective", it->second))
        {
          args.push_back("--perspective");
        }
        continue;
      }
      args.push_back("--" + name);
      args.push_back(it->second);
    }
  }
  return args;
}

Arguments
ViewSession::Parse(const ViewParameters & p) const
{
  try
  {
    std::vector<std::string> args = this->CommandArguments(p);
    std::vector<char *> argv;
    for (auto & s : args)
    {
      argv.push_back(&s[0]);
    }
    Arguments a;
    ParseInputCommand(int(argv.size()), argv.data(), RenderOptions, RenderFlags, "", a);
    if (a.Has("--size"))
    {
      // SetCamera checks the form; the server caps the pixels.
      const std::string size = a.Get("--size");
      const auto x = size.find('x');
      const double w = Number("--size", size.substr(0, x));
      const double h = x == std::string::npos ? w : Number("--size", size.substr(x + 1));
      if (w * h > m_MaxPixels)
      {
        throw BadRequest("size " + size + " is more than the " + std::to_string(long(m_MaxPixels)) +
                         " pixels the server renders (colorvol view --max-size)");
      }
    }
    return a;
  }
  catch (const UsageError & e)
  {
    throw BadRequest(e.what());
  }
  catch (const Failure & e)
  {
    throw BadRequest(e.what());
  }
}

void
ViewSession::Check(const Arguments & a)
{
  // On the job itself, as a render sets it (it waits for the render in flight).
  this->SetOpacityOptions(a);
  try
  {
    m_Job->SetView(a);
    m_Job->GetCaster()->UpdateOutputInformation();
  }
  catch (const UsageError & e)
  {
    throw BadRequest(e.what());
  }
  catch (const Failure & e)
  {
    throw BadRequest(e.what());
  }
  catch (const itk::ExceptionObject & e)
  {
    m_Job->GetCaster()->ResetPipeline();
    throw BadRequest(itk::ImageFileChecks::OneLine(e));
  }
}

std::string
ViewSession::Command(const ViewParameters & p)
{
  std::string line;
  const Arguments a = this->Parse(p);
  {
    std::lock_guard<std::mutex> lock(m_Mutex);
    this->Check(a); // the parameters a render would refuse are refused here
  }
  for (const auto & arg : this->CommandArguments(p))
  {
    line += (line.empty() ? "" : " ") + ShellQuoted(arg);
  }
  return line;
}

bool
ViewSession::SetOpacityOptions(const Arguments & a)
{
  try
  {
    if (!m_Job->SetOpacityOptions(a))
    {
      return false;
    }
    // The records of the old opacity go before the new ones are built, and their memory back to
    // the system: the next render may build on another request thread, whose malloc arena would
    // not reuse it, and hold a budget's worth beside the freed one.
    m_Job->GetCaster()->ReleaseRecords();
#if defined(__GLIBC__)
    malloc_trim(0);
#endif
    return true;
  }
  catch (const UsageError & e)
  {
    throw BadRequest(e.what());
  }
  catch (const Failure & e)
  {
    throw BadRequest(e.what());
  }
}

void
ViewSession::AbortRunning()
{
  // The render in flight stops at its next check of ITK's abort flag (its threads check it as
  // they finish rows or bricks; only the updating thread sends progress events).
  std::lock_guard<std::mutex> running(m_RunningMutex);
  for (itk::ProcessObject * filter : m_Running)
  {
    filter->AbortGenerateDataOn();
  }
}

void
ViewSession::MakeCoarse(RenderCaster * caster) const
{
  // Fewer pixels and half the samples: the same view, about 2 f^2 times faster.
  auto size = caster->GetOutputSize();
  for (unsigned int k = 0; k < 2; ++k)
  {
    size[k] = std::max<itk::SizeValueType>(1, size[k] / m_CoarseFactor);
  }
  caster->SetOutputSize(size);
  const auto spacing = m_Job->GetImage()->GetSpacing();
  const double smallest = std::min({ spacing[0], spacing[1], spacing[2] });
  caster->SetSampleDistance(2.0 * (caster->GetSampleDistance() > 0.0 ? caster->GetSampleDistance() : smallest));
}

/** While it lives, a newer request than \a ticket aborts the session's caster and opacity filter
 * (ITK's abort, set by that request and by these progress observers, which also catch a request
 * that came as a filter started), and each opacity run is counted; its end removes the observers
 * and clears the abort flags. The caster is aborted per band of rows or between bricks, the
 * opacity filter per brick or whole: the next update after an abort computes what was cut short
 * again. */
class ViewSession::AbortWatch
{
public:
  AbortWatch(ViewSession & session, uint64_t ticket) : m_Session(session)
  {
    RenderJob & job = *session.m_Job;
    const std::vector<itk::ProcessObject *> filters = { job.GetCaster(), job.GetOpacityFilter() };
    {
      std::lock_guard<std::mutex> running(session.m_RunningMutex);
      session.m_Running = filters;
    }
    for (itk::ProcessObject * filter : filters)
    {
      filter->SetAbortGenerateData(false);
      const std::function<void()> check = [&session, ticket, filter] {
        if (session.m_Latest.load() != ticket)
        {
          filter->AbortGenerateDataOn();
        }
      };
      m_Tags.emplace_back(filter,
                          filter->AddObserver(itk::ProgressEvent(),
                                              std::function<void(const itk::EventObject &)>(
                                                [check](const itk::EventObject &) { check(); })));
    }
    m_Tags.emplace_back(
      job.GetOpacityFilter(),
      job.GetOpacityFilter()->AddObserver(itk::StartEvent(),
                                          std::function<void(const itk::EventObject &)>(
                                            [&session](const itk::EventObject &) { ++session.m_OpacityRuns; })));
  }
  ~AbortWatch()
  {
    {
      std::lock_guard<std::mutex> running(m_Session.m_RunningMutex);
      m_Session.m_Running.clear();
    }
    for (const auto & t : m_Tags)
    {
      t.first->RemoveObserver(t.second);
      t.first->SetAbortGenerateData(false);
    }
  }
  AbortWatch(const AbortWatch &) = delete;
  AbortWatch &
  operator=(const AbortWatch &) = delete;

private:
  ViewSession & m_Session;
  std::vector<std::pair<itk::ProcessObject *, unsigned long>> m_Tags;
};

ViewSession::Frame
ViewSession::Render(const ViewParameters & p, bool coarse)
{
  const Arguments a = this->Parse(p);
  const uint64_t ticket = ++m_Latest;
  this->AbortRunning();
  std::lock_guard<std::mutex> lock(m_Mutex);
  if (ticket != m_Latest)
  {
    throw Superseded();
  }
  const auto start = std::chrono::steady_clock::now();
  Frame frame;
  frame.opacityChanged = this->SetOpacityOptions(a);
  RenderCaster * caster = m_Job->GetCaster();
  try
  {
    m_Job->SetView(a);
  }
  catch (const UsageError & e)
  {
    throw BadRequest(e.what());
  }
  catch (const Failure & e)
  {
    throw BadRequest(e.what());
  }
  if (coarse)
  {
    this->MakeCoarse(caster);
  }
  {
    const AbortWatch watch(*this, ticket);
    if (ticket != m_Latest)
    {
      throw Superseded();
    }
    try
    {
      caster->UpdateLargestPossibleRegion(); // the frame's size changes from request to request
    }
    catch (const itk::ProcessAborted &)
    {
      // An update that threw leaves the pipeline's filters marked as updating, so that the next
      // Update would return at once with the old image: ITK's ResetPipeline clears that.
      caster->ResetPipeline();
      throw Superseded();
    }
    catch (const itk::ExceptionObject & e)
    {
      caster->ResetPipeline();
      throw BadRequest(itk::ImageFileChecks::OneLine(e));
    }
  }
  frame.renderMilliseconds =
    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  frame.png = itk::EncodeRendering(caster->GetOutput(), "frame.png", coarse ? 1 : 0);
  frame.opacityRuns = m_OpacityRuns;
  frame.width = unsigned(caster->GetOutputSize()[0]);
  frame.height = unsigned(caster->GetOutputSize()[1]);
  frame.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (coarse)
  {
    // Aim at about 60 ms a coarse frame: a quarter of the pixels per step of the factor.
    if (frame.milliseconds > 90.0 && m_CoarseFactor < 8)
    {
      m_CoarseFactor *= 2;
    }
    else if (frame.milliseconds < 20.0 && m_CoarseFactor > 2)
    {
      m_CoarseFactor /= 2;
    }
  }
  return frame;
}

std::string
ViewSession::Histogram(const ViewParameters & p)
{
  const Arguments a = this->Parse(p);
  std::lock_guard<std::mutex> lock(m_Mutex);
  this->Check(a);
  const std::string key = RenderJob::OpacityKey(a);
  if (key == m_HistogramKey && !m_Histogram.empty())
  {
    return m_Histogram;
  }
  this->SetOpacityOptions(a);
  std::vector<double> bins(64, 0.0);
  double zero = 0.0;
  bool sampled = false;
  itk::ImageSource<FloatImage> * masked = m_Job->GetMaskedOpacity();
  try
  {
    masked->UpdateOutputInformation();
    const FloatImage::RegionType whole = masked->GetOutput()->GetLargestPossibleRegion();
    m_Job->GetCaster()->UpdateOutputInformation();
    if (m_Job->GetCaster()->GetBrickSizeUsed() == 0)
    {
      // The opacity the caster renders, whole: computed only when its options changed.
      masked->GetOutput()->SetRequestedRegion(whole);
      masked->Update();
      CountOpacity(masked->GetOutput(), whole, bins, zero);
    }
    else
    {
      // Too large to hold: eight slices spread through the volume, each computed on its own
      // (the caster's bricks are not disturbed: another opacity pipeline of the same input).
      sampled = true;
      auto opacity = MakeOpacityFilter(m_Job->GetImage(), m_Job->GetSettings());
      auto maskedCopy = MaskedOpacity(opacity, m_Job->GetSettings());
      const itk::SizeValueType depth = whole.GetSize(2);
      const unsigned int slices = unsigned(std::min<itk::SizeValueType>(8, depth));
      for (unsigned int s = 0; s < slices; ++s)
      {
        FloatImage::RegionType slab = whole;
        slab.SetIndex(2, whole.GetIndex(2) + itk::IndexValueType((2 * s + 1) * depth / (2 * slices)));
        slab.SetSize(2, 1);
        maskedCopy->GetOutput()->SetRequestedRegion(slab);
        maskedCopy->Update();
        CountOpacity(maskedCopy->GetOutput(), slab, bins, zero);
      }
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    m_Job->GetCaster()->ResetPipeline(); // and the opacity filters upstream of it
    throw BadRequest(itk::ImageFileChecks::OneLine(e));
  }
  std::ostringstream os;
  os << "{\"bins\":" << JsonArray(bins, unsigned(bins.size())) << ",\"transparent\":" << zero
     << ",\"sampled\":" << (sampled ? "true" : "false") << ",\"tf\":" << Json(a.Get("--tf", "luv-grad")) << "}";
  m_HistogramKey = key;
  m_Histogram = os.str();
  return m_Histogram;
}

std::string
ViewSession::Info() const
{
  const RGBImage * image = m_Job->GetImage();
  const auto region = image->GetLargestPossibleRegion();
  const auto spacing = image->GetSpacing();
  const auto origin = image->GetOrigin();
  const RenderCaster * caster = m_Job->GetCaster();
  // The box of the voxel centres in physical space: its centre and half extent per axis.
  double lo[3] = { std::numeric_limits<double>::max(),
                   std::numeric_limits<double>::max(),
                   std::numeric_limits<double>::max() };
  double hi[3] = { -lo[0], -lo[1], -lo[2] };
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    RGBImage::IndexType index;
    for (unsigned int k = 0; k < 3; ++k)
    {
      index[k] = region.GetIndex(k) + ((corner >> k) & 1u ? itk::IndexValueType(region.GetSize(k)) - 1 : 0);
    }
    RGBImage::PointType point;
    image->TransformIndexToPhysicalPoint(index, point);
    for (unsigned int k = 0; k < 3; ++k)
    {
      lo[k] = std::min(lo[k], point[k]);
      hi[k] = std::max(hi[k], point[k]);
    }
  }
  double center[3], half[3];
  for (unsigned int k = 0; k < 3; ++k)
  {
    center[k] = 0.5 * (lo[k] + hi[k]);
    half[k] = 0.5 * (hi[k] - lo[k]);
  }
  std::ostringstream os;
  os.precision(17);
  os << "{\"input\":" << Json(m_Input) << ",\"size\":" << JsonArray(region.GetSize(), 3)
     << ",\"index\":" << JsonArray(region.GetIndex(), 3) << ",\"spacing\":" << JsonArray(spacing, 3)
     << ",\"origin\":" << JsonArray(origin, 3) << ",\"center\":" << JsonArray(center, 3)
     << ",\"halfExtent\":" << JsonArray(half, 3) << ",\"maxPixels\":" << m_MaxPixels << ",\"transferFunctions\":[";
  bool first = true;
  for (const auto & name : itk::PhotographicTransferFunction::Names())
  {
    TransferFunctionEnum tf;
    itk::PhotographicTransferFunction::FromName(name, tf);
    os << (first ? "" : ",") << "{\"name\":" << Json(name)
       << ",\"scale\":" << itk::PhotographicTransferFunction::DefaultScale(tf) << "}";
    first = false;
  }
  os << "],\"first\":{\"tf\":" << Json(m_First.Get("--tf", "luv-grad"));
  for (const char * name : { "--scale", "--exponent", "--background", "--background-tolerance" })
  {
    if (m_First.Has(name))
    {
      os << "," << Json(std::string(name).substr(2)) << ":" << Json(m_First.Get(name));
    }
  }
  os << ",\"view\":" << JsonArray(caster->GetViewDirection(), 3) << ",\"up\":" << JsonArray(caster->GetViewUp(), 3)
     << ",\"shading\":" << (caster->GetShading() ? "true" : "false")
     << ",\"shadows\":" << (caster->GetShadows() ? "true" : "false") << ",\"zoom\":" << caster->GetZoom()
     << ",\"perspective\":" << (caster->GetProjection() == RenderCaster::ProjectionEnum::Perspective ? "true" : "false")
     << "}}";
  return os.str();
}
} // namespace colorvol
