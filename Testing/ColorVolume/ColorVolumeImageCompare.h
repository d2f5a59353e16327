/*=========================================================================
 *
 *  ColorVol: per-channel image comparison for color baselines (OpenImageIO).
 *
 *  ITK's test-driver --compare reads RGB images as luminance, so a pure blue and a dark red of
 *  equal luminance compare equal. Color baselines are compared here channel by channel with
 *  OpenImageIO's ImageBufAlgo::compare.
 *
 *=========================================================================*/
#ifndef ColorVolumeImageCompare_h
#define ColorVolumeImageCompare_h

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <string>

namespace ColorVolumeTest
{
struct ChannelComparison
{
  bool ok{ false };     // same size and channel count, and no value beyond the tolerance
  std::string error;    // why the images could not be compared
  double maxError{ 0 }; // largest per-channel difference, in [0, 1] units of the format
  size_t failures{ 0 }; // channel values beyond the tolerance
};

/** Compares \a test against \a baseline channel by channel; values are normalised to [0, 1] by
 * OpenImageIO (8-bit code 1 = 1/255). */
inline ChannelComparison
CompareChannels(const std::string & baseline, const std::string & test, double tolerance)
{
  ChannelComparison result;
  OIIO::ImageBuf a(baseline), b(test);
  if (!a.read() || !b.read())
  {
    result.error = "cannot read " + (a.has_error() ? baseline + ": " + a.geterror() : test + ": " + b.geterror());
    return result;
  }
  if (a.spec().width != b.spec().width || a.spec().height != b.spec().height ||
      a.spec().nchannels != b.spec().nchannels)
  {
    result.error = "size or channel count differ";
    return result;
  }
  const OIIO::ImageBufAlgo::CompareResults r = OIIO::ImageBufAlgo::compare(a, b, tolerance, tolerance);
  result.maxError = r.maxerror;
  result.failures = static_cast<size_t>(r.nfail);
  result.ok = !r.error && r.nfail == 0;
  return result;
}
} // namespace ColorVolumeTest

#endif
