/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorImageFileComparison_h
#define itkColorImageFileComparison_h

#include "itkAtomicImageFileWriter.h"
#include "itkImage.h"
#include "itkMacro.h"
#include "itkObject.h"
#include "itkObjectFactory.h"
#include "itkRGBPixel.h"

#include <OpenImageIO/imagebuf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace itk
{
/** \class ColorImageFileComparison
 * \brief Compares two image files channel by channel, as a color regression test must: ITK's test
 * driver reads RGB as luminance, so that a pure blue and an equally bright red compare equal.
 *
 * Both files are read by OpenImageIO (any format it reads; values normalised to [0, 1] of the
 * format's range: an 8-bit code is 1/255). They are equal within Tolerance when they have the same
 * size and channel count and no channel of any pixel differs by more than Tolerance (to float
 * rounding). Compare() fills, per channel, the largest and the RMS difference, and the number of
 * pixels with a channel beyond the tolerance; GetSummary() says it in one line. Files of different
 * sizes or channel counts differ (GetSummary() gives both). With a DiffFileName, Compare() also
 * writes an 8-bit RGB image of the differences (|A - B| per color channel, at least the alpha
 * difference, times DiffGain; the slices of a volume one under the other) for looking at where
 * they are; it is written atomically, as AtomicImageFileWriter writes.
 *
 * SetBaselineFileName, SetTestFileName, SetTolerance (default 0: bit-exact values), Compare().
 * A file that cannot be read is not an exception: IsEqual() is false and GetError() says why.
 *
 * \ingroup ColorVolumeIO
 */
class ColorImageFileComparison : public Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ColorImageFileComparison);

  using Self = ColorImageFileComparison;
  using Superclass = Object;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(ColorImageFileComparison, Object);

  itkSetStringMacro(BaselineFileName);
  itkGetStringMacro(BaselineFileName);
  itkSetStringMacro(TestFileName);
  itkGetStringMacro(TestFileName);
  /** The largest allowed difference of a channel value, in [0, 1] units of the format. */
  itkSetMacro(Tolerance, double);
  itkGetConstMacro(Tolerance, double);
  /** Where to write the difference image (empty: none). */
  itkSetStringMacro(DiffFileName);
  itkGetStringMacro(DiffFileName);
  /** The difference image's amplification (default 8). */
  itkSetMacro(DiffGain, double);
  itkGetConstMacro(DiffGain, double);

  /** Reads both files and compares them; true when they are equal within the tolerance. */
  bool
  Compare();

  bool
  IsEqual() const
  {
    return m_Equal;
  }
  /** Why the files could not be compared (empty when they could). */
  const std::string &
  GetError() const
  {
    return m_Error;
  }
  /** Per channel: the largest and the root-mean-square difference. */
  const std::vector<double> &
  GetMaximumDifferences() const
  {
    return m_MaximumDifferences;
  }
  const std::vector<double> &
  GetRMSDifferences() const
  {
    return m_RMSDifferences;
  }
  /** The pixels with a channel beyond the tolerance, and all of them. */
  uint64_t
  GetNumberOfFailingPixels() const
  {
    return m_FailingPixels;
  }
  uint64_t
  GetNumberOfPixels() const
  {
    return m_Pixels;
  }
  /** One line: equal or not, the tolerance, per channel the largest difference (and in 8-bit codes),
   * the failing pixels. */
  std::string
  GetSummary() const;

protected:
  ColorImageFileComparison() = default;
  ~ColorImageFileComparison() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "BaselineFileName: " << m_BaselineFileName << std::endl;
    os << indent << "TestFileName: " << m_TestFileName << std::endl;
    os << indent << "Tolerance: " << m_Tolerance << std::endl;
    os << indent << "Summary: " << this->GetSummary() << std::endl;
  }

private:
  /** \a path's pixels as floats, and its spec; false (and m_Error) when it cannot be read. */
  bool
  Read(const std::string & path, std::vector<float> & pixels, OIIO::ImageSpec & spec);
  void
  WriteDiff(const std::vector<float> & a, const std::vector<float> & b, const OIIO::ImageSpec & spec);

  std::string m_BaselineFileName;
  std::string m_TestFileName;
  std::string m_DiffFileName;
  double m_Tolerance{ 0.0 };
  double m_DiffGain{ 8.0 };
  bool m_Equal{ false };
  std::string m_Error{ "not compared yet" };
  std::string m_Mismatch;
  std::vector<double> m_MaximumDifferences;
  std::vector<double> m_RMSDifferences;
  uint64_t m_FailingPixels{ 0 };
  uint64_t m_Pixels{ 0 };
  std::vector<std::string> m_ChannelNames;
};

inline bool
ColorImageFileComparison::Read(const std::string & path, std::vector<float> & pixels, OIIO::ImageSpec & spec)
{
  OIIO::ImageBuf buffer(path);
  if (!buffer.read(0, 0, true, OIIO::TypeDesc::FLOAT))
  {
    std::string why = buffer.geterror();
    std::replace(why.begin(), why.end(), '\n', ' ');
    m_Error = "cannot read '" + path + "': " + why;
    return false;
  }
  spec = buffer.spec();
  pixels.resize(size_t(spec.width) * size_t(spec.height) * size_t(std::max(spec.depth, 1)) * size_t(spec.nchannels));
  if (!buffer.get_pixels(buffer.roi(), OIIO::TypeDesc::FLOAT, pixels.data()))
  {
    m_Error = "cannot read the pixels of '" + path + "'";
    return false;
  }
  return true;
}

inline bool
ColorImageFileComparison::Compare()
{
  m_Equal = false;
  m_MaximumDifferences.clear();
  m_RMSDifferences.clear();
  m_FailingPixels = m_Pixels = 0;
  m_Mismatch.clear();
  if (!(std::isfinite(m_Tolerance) && m_Tolerance >= 0.0))
  {
    itkExceptionMacro(<< "Tolerance must be finite and >= 0, got " << m_Tolerance);
  }
  std::vector<float> a, b;
  OIIO::ImageSpec sa, sb;
  if (!this->Read(m_BaselineFileName, a, sa) || !this->Read(m_TestFileName, b, sb))
  {
    return false;
  }
  m_Error.clear();
  if (sa.width != sb.width || sa.height != sb.height || sa.depth != sb.depth || sa.nchannels != sb.nchannels)
  {
    const auto shape = [](const OIIO::ImageSpec & s) {
      return std::to_string(s.width) + "x" + std::to_string(s.height) +
             (s.depth > 1 ? "x" + std::to_string(s.depth) : std::string()) + " pixels of " +
             std::to_string(s.nchannels) + " channels";
    };
    m_Mismatch = shape(sa) + " against " + shape(sb);
    return false;
  }
  m_ChannelNames = sa.channelnames;
  const size_t channels = size_t(sa.nchannels);
  m_Pixels = channels ? a.size() / channels : 0;
  m_MaximumDifferences.assign(channels, 0.0);
  std::vector<double> squares(channels, 0.0);
  const double limit = m_Tolerance * (1.0 + 1e-6) + 1e-9; // float rounding of code / max
  for (size_t p = 0; p < m_Pixels; ++p)
  {
    bool fails = false;
    for (size_t c = 0; c < channels; ++c)
    {
      const double d = std::abs(double(a[p * channels + c]) - double(b[p * channels + c]));
      const double e = std::isfinite(d) ? d : (a[p * channels + c] == b[p * channels + c] ? 0.0 : HUGE_VAL);
      m_MaximumDifferences[c] = std::max(m_MaximumDifferences[c], e);
      squares[c] += e * e;
      fails = fails || e > limit;
    }
    m_FailingPixels += fails ? 1 : 0;
  }
  for (size_t c = 0; c < channels; ++c)
  {
    m_RMSDifferences.push_back(m_Pixels ? std::sqrt(squares[c] / double(m_Pixels)) : 0.0);
  }
  m_Equal = m_FailingPixels == 0;
  if (!m_DiffFileName.empty())
  {
    this->WriteDiff(a, b, sa);
  }
  return m_Equal;
}

inline void
ColorImageFileComparison::WriteDiff(const std::vector<float> & a,
                                    const std::vector<float> & b,
                                    const OIIO::ImageSpec & spec)
{
  using DiffImage = Image<RGBPixel<uint8_t>, 2>;
  const size_t channels = size_t(spec.nchannels);
  const size_t colors = std::min<size_t>(channels, 3);
  auto diff = DiffImage::New();
  diff->SetRegions(DiffImage::SizeType{ { SizeValueType(spec.width), SizeValueType(m_Pixels / size_t(spec.width)) } });
  diff->Allocate();
  RGBPixel<uint8_t> * out = diff->GetBufferPointer();
  for (size_t p = 0; p < m_Pixels; ++p)
  {
    const double alpha = channels == 4 ? std::abs(double(a[p * 4 + 3]) - double(b[p * 4 + 3])) : 0.0;
    for (size_t c = 0; c < 3; ++c)
    {
      const size_t k = p * channels + std::min(c, colors - 1);
      const double d = std::max(std::abs(double(a[k]) - double(b[k])), alpha) * m_DiffGain;
      out[p][c] = static_cast<uint8_t>(std::lround(255.0 * std::min(1.0, std::isfinite(d) ? d : 1.0)));
    }
  }
  WriteImageFileAtomically(diff.GetPointer(), m_DiffFileName);
}

inline std::string
ColorImageFileComparison::GetSummary() const
{
  if (!m_Error.empty())
  {
    return "not compared: " + m_Error;
  }
  if (!m_Mismatch.empty())
  {
    return "differ: " + m_Mismatch;
  }
  std::ostringstream os;
  os << (m_Equal ? "equal" : "differ") << " within " << m_Tolerance << " (" << m_Tolerance * 255.0
     << " 8-bit codes): largest difference";
  for (size_t c = 0; c < m_MaximumDifferences.size(); ++c)
  {
    const std::string name = c < m_ChannelNames.size() ? m_ChannelNames[c] : std::to_string(c);
    char value[64];
    std::snprintf(value,
                  sizeof(value),
                  " %s %.6g (%.3g codes)",
                  name.c_str(),
                  m_MaximumDifferences[c],
                  m_MaximumDifferences[c] * 255.0);
    os << (c ? "," : "") << value;
  }
  os << "; " << m_FailingPixels << " of " << m_Pixels << " pixels beyond the tolerance";
  return os.str();
}
} // end namespace itk

#endif
