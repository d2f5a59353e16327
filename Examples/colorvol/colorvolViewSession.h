/*=========================================================================
 *
 *  colorvol view: the rendering session behind the page. A request's parameters are the options
 *  of colorvol render, checked by the tool's own parser and set on one RenderJob, so that the
 *  page's frame and the command line it copies are the same rendering.
 *
 *=========================================================================*/
#ifndef colorvolViewSession_h
#define colorvolViewSession_h

#include "colorvolArguments.h"
#include "colorvolRenderJob.h"

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace colorvol
{
/** A request's parameters (name -> values, as the query string gives them). */
using ViewParameters = std::multimap<std::string, std::string>;

/** A bad request: answered with 400 and this one line. */
struct BadRequest : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

/** A render that a newer one replaced before or while it ran (answered with 409). */
struct Superseded : std::runtime_error
{
  Superseded() : std::runtime_error("superseded by a newer request") {}
};

class ViewSession
{
public:
  /** \a a: colorvol view's parsed command line (the input, its options, the first opacity and
   * view options); \a maxPixels caps a frame's width x height. Reads or streams the input. */
  ViewSession(const Arguments & a, double maxPixels);

  /** A rendered frame: the PNG colorvol render writes for the same options (full quality: the
   * same bytes), and how long it took. */
  struct Frame
  {
    std::vector<unsigned char> png;
    double milliseconds{ 0.0 };       // in all
    double renderMilliseconds{ 0.0 }; // of which the rendering (the rest: the PNG)
    unsigned int width{ 0 }, height{ 0 };
    bool opacityChanged{ false };
    uint64_t opacityRuns{ 0 }; // the opacity filter's updates so far (whole, or one per brick)
  };

  /** Renders \a p: \a coarse gives a frame of fewer pixels and samples (for a view being
   * dragged; its size adapts so that such frames take about 60 ms). The newest request is the
   * one that renders: an older one, waiting or running, ends with Superseded (a running one
   * through ITK's abort, which its progress observer sets). BadRequest for a bad parameter,
   * checked before it replaces anything. */
  Frame
  Render(const ViewParameters & p, bool coarse);

  /** The colorvol render command line that writes \a p's full-quality frame (shell-quoted). */
  std::string
  Command(const ViewParameters & p);

  /** The opacity histogram for \a p's opacity options, as JSON: 64 bins over (0, 1], the count of
   * transparent voxels, whether it is of sampled slices (a volume rendered brick by brick). */
  std::string
  Histogram(const ViewParameters & p);

  /** The volume and the page's first state, as JSON. */
  std::string
  Info() const;

private:
  class AbortWatch;
  /** Aborts the render in flight (at its next check of ITK's abort flag). */
  void
  AbortRunning();
  /** A coarse frame of the view set on \a caster: the pixels divided by m_CoarseFactor along
   * each side, twice the sample distance. */
  void
  MakeCoarse(RenderCaster * caster) const;
  /** The command line of \a p as colorvol render's arguments (argv[0] "colorvol"). */
  std::vector<std::string>
  CommandArguments(const ViewParameters & p) const;
  /** CommandArguments parsed (BadRequest for what the parser refuses). */
  Arguments
  Parse(const ViewParameters & p) const;
  bool
  SetOpacityOptions(const Arguments & a);
  /** Sets \a a on the job as Render does, without rendering (BadRequest for what it refuses);
   * m_Mutex held. */
  void
  Check(const Arguments & a);

  std::string m_Input;                     // as colorvol render reads it from any folder
  std::vector<std::string> m_InputOptions; // the view's input options, passed on
  Arguments m_First;
  double m_MaxPixels;
  std::unique_ptr<RenderJob> m_Job;
  std::mutex m_Mutex;
  std::atomic<uint64_t> m_Latest{ 0 };
  std::mutex m_RunningMutex;                   // guards m_Running
  std::vector<itk::ProcessObject *> m_Running; // the filters of the render in flight
  unsigned int m_CoarseFactor{ 2 };
  uint64_t m_OpacityRuns{ 0 };
  std::string m_HistogramKey, m_Histogram;
};
} // namespace colorvol

#endif
