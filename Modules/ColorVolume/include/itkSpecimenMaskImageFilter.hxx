/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSpecimenMaskImageFilter_hxx
#define itkSpecimenMaskImageFilter_hxx

#include "itkSpecimenMaskImageFilter.h"

#include "itkBinaryFillholeImageFilter.h"
#include "itkConnectedComponentImageFilter.h"
#include "itkFlatStructuringElement.h"
#include "itkGrayscaleDilateImageFilter.h"
#include "itkGrayscaleMorphologicalOpeningImageFilter.h"
#include "itkPlatformMultiThreader.h"
#include "itkProgressReporter.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace itk
{
namespace SpecimenMaskDetail
{
using SliceImage = Image<unsigned char, 2>;
using LabelImage = Image<uint32_t, 2>;

/** A slice's pixels: class (Rest, Medium, Frame), near the frame's color and gray (dark),
 * chromatic, and the hue's unit vector of chromatic pixels. */
struct SlicePixels
{
  enum : unsigned char
  {
    Rest = 0,
    Medium = 1,
    Frame = 2
  };
  long nx{ 0 }, ny{ 0 };
  std::vector<unsigned char> cls, dark, chromatic;
  std::vector<float> hueU, hueV;
};

inline SliceImage::Pointer
MakeSlice(long nx, long ny, const std::vector<unsigned char> & values)
{
  auto image = SliceImage::New();
  image->SetRegions(Size<2>{ { SizeValueType(nx), SizeValueType(ny) } });
  image->Allocate();
  std::memcpy(image->GetBufferPointer(), values.data(), values.size());
  return image;
}

/** The 4-connected components of \a binary (ConnectedComponentImageFilter) and their \a count. */
inline LabelImage::Pointer
Label(SliceImage * binary, ThreadIdType units, SizeValueType & count)
{
  auto components = ConnectedComponentImageFilter<SliceImage, LabelImage>::New();
  components->SetNumberOfWorkUnits(units);
  components->SetInput(binary);
  components->SetFullyConnected(false);
  components->SetBackgroundValue(0);
  components->Update();
  count = components->GetObjectCount();
  LabelImage::Pointer labels = components->GetOutput();
  labels->DisconnectPipeline();
  return labels;
}

/** The frame: the dark components that touch the slice's border become Frame. */
inline void
MarkFrame(SlicePixels & px, ThreadIdType units)
{
  const long nx = px.nx, ny = px.ny;
  SizeValueType count = 0;
  const auto labels = Label(MakeSlice(nx, ny, px.dark), units, count);
  const uint32_t * l = labels->GetBufferPointer();
  std::vector<unsigned char> border(size_t(count) + 1, 0);
  for (long x = 0; x < nx; ++x)
  {
    border[l[size_t(x)]] = border[l[size_t((ny - 1) * nx + x)]] = 1;
  }
  for (long y = 0; y < ny; ++y)
  {
    border[l[size_t(y * nx)]] = border[l[size_t(y * nx + nx - 1)]] = 1;
  }
  border[0] = 0;
  for (size_t p = 0; p < px.cls.size(); ++p)
  {
    if (border[l[p]])
    {
      px.cls[p] = SlicePixels::Frame;
    }
  }
}

/** Which of the \a count components \a l are the specimen (index 0, the background, never): tissue
 * lies in the medium (at least \a minimumOutline of its outline, the slice's edge not counted) and
 * is mostly chromatic; the specimen is the largest tissue component and those within
 * \a maximumHue degrees of its mean hue and of at least \a minimumArea of its area. */
inline std::vector<unsigned char>
KeepSpecimen(const SlicePixels & px,
             const uint32_t * l,
             SizeValueType count,
             double minimumOutline,
             double maximumHue,
             double minimumArea)
{
  const long nx = px.nx, ny = px.ny;
  struct Stats
  {
    size_t area{ 0 }, chromatic{ 0 }, outline{ 0 }, mediumOutline{ 0 };
    double hueU{ 0.0 }, hueV{ 0.0 };
  };
  std::vector<Stats> stats(size_t(count) + 1);
  for (long y = 0; y < ny; ++y)
  {
    for (long x = 0; x < nx; ++x)
    {
      const size_t p = size_t(y * nx + x);
      const uint32_t k = l[p];
      if (k == 0)
      {
        continue;
      }
      Stats & s = stats[k];
      ++s.area;
      s.chromatic += px.chromatic[p];
      s.hueU += px.hueU[p];
      s.hueV += px.hueV[p];
      const long nbx[4] = { x - 1, x + 1, x, x };
      const long nby[4] = { y, y, y - 1, y + 1 };
      for (int j = 0; j < 4; ++j)
      {
        if (nbx[j] < 0 || nby[j] < 0 || nbx[j] >= nx || nby[j] >= ny)
        {
          continue; // the slice's edge is not an outline
        }
        const size_t q = size_t(nby[j] * nx + nbx[j]);
        if (l[q] != k)
        {
          ++s.outline;
          s.mediumOutline += px.cls[q] == SlicePixels::Medium ? 1 : 0;
        }
      }
    }
  }
  std::vector<unsigned char> keep(size_t(count) + 1, 0);
  size_t seed = 0;
  for (size_t k = 1; k <= size_t(count); ++k)
  {
    const Stats & s = stats[k];
    const bool inMedium = s.outline == 0 || double(s.mediumOutline) >= minimumOutline * double(s.outline);
    keep[k] = inMedium && 2 * s.chromatic >= s.area ? 1 : 0;
    seed = keep[k] && (seed == 0 || s.area > stats[seed].area) ? k : seed;
  }
  const double cosine = std::cos(maximumHue * 3.14159265358979323846 / 180.0);
  for (size_t k = 1; k <= size_t(count); ++k)
  {
    const Stats & s = stats[k];
    const double norm = std::hypot(s.hueU, s.hueV) * std::hypot(stats[seed].hueU, stats[seed].hueV);
    const bool hue = k == seed || maximumHue >= 180.0 ||
                     (norm > 0.0 && (s.hueU * stats[seed].hueU + s.hueV * stats[seed].hueV) >= cosine * norm);
    keep[k] = keep[k] && hue && double(s.area) >= minimumArea * double(stats[seed].area) ? 1 : 0;
  }
  return keep;
}
} // namespace SpecimenMaskDetail

template <typename TInputImage, typename TOutputImage>
void
SpecimenMaskImageFilter<TInputImage, TOutputImage>::VerifyPreconditions() ITKv5_CONST
{
  Superclass::VerifyPreconditions();
  const auto check = [this](const char * name, double value, bool ok) {
    if (!ok)
    {
      itkExceptionMacro(<< name << " is " << value << "; it must be a finite number in its range");
    }
  };
  check("FrameDistance", m_FrameDistance, std::isfinite(m_FrameDistance) && m_FrameDistance >= 0.0);
  check("MinimumMediumOutline",
        m_MinimumMediumOutline,
        std::isfinite(m_MinimumMediumOutline) && m_MinimumMediumOutline >= 0.0 && m_MinimumMediumOutline <= 1.0);
  check("MinimumChroma", m_MinimumChroma, std::isfinite(m_MinimumChroma) && m_MinimumChroma >= 0.0);
  check("MinimumRelativeArea",
        m_MinimumRelativeArea,
        std::isfinite(m_MinimumRelativeArea) && m_MinimumRelativeArea >= 0.0 && m_MinimumRelativeArea <= 1.0);
  check("MaximumHueDifference",
        m_MaximumHueDifference,
        std::isfinite(m_MaximumHueDifference) && m_MaximumHueDifference >= 0.0 && m_MaximumHueDifference <= 180.0);
  if (m_OpeningRadius > 16)
  {
    itkExceptionMacro(<< "OpeningRadius is " << m_OpeningRadius << "; at most 16 pixels");
  }
}

template <typename TInputImage, typename TOutputImage>
void
SpecimenMaskImageFilter<TInputImage, TOutputImage>::EnlargeOutputRequestedRegion(DataObject * output)
{
  Superclass::EnlargeOutputRequestedRegion(output);
  auto * image = dynamic_cast<TOutputImage *>(output);
  if (!image)
  {
    return;
  }
  OutputRegionType region = image->GetRequestedRegion();
  const OutputRegionType & largest = image->GetLargestPossibleRegion();
  for (unsigned int k = 0; k < 2; ++k)
  {
    region.SetIndex(k, largest.GetIndex(k));
    region.SetSize(k, largest.GetSize(k));
  }
  image->SetRequestedRegion(region);
}

template <typename TInputImage, typename TOutputImage>
void
SpecimenMaskImageFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  auto * input = const_cast<TInputImage *>(this->GetInput());
  if (!input)
  {
    return;
  }
  typename TInputImage::RegionType region = input->GetLargestPossibleRegion();
  if constexpr (ImageDimension == 3)
  {
    const OutputRegionType & out = this->GetOutput()->GetRequestedRegion();
    region.SetIndex(2, out.GetIndex(2));
    region.SetSize(2, out.GetSize(2));
  }
  input->SetRequestedRegion(region);
}

template <typename TInputImage, typename TOutputImage>
void
SpecimenMaskImageFilter<TInputImage, TOutputImage>::GenerateData()
{
  TOutputImage * output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  output->Allocate();
  const OutputRegionType region = output->GetRequestedRegion();
  const size_t perSlice = size_t(region.GetSize(0)) * size_t(region.GetSize(1));
  const SizeValueType slices = ImageDimension == 3 ? region.GetSize(ImageDimension - 1) : 1;
  const bool found = m_MediumModel && m_MediumModel->Found();
  // Slices are independent: with several slices and work units each work unit takes whole slices
  // (their ITK filters on one work unit), else one slice's filters take the work units.
  const ThreadIdType units = this->GetNumberOfWorkUnits();
  const bool acrossSlices = units > 1 && slices > 1;
  const auto slice = [&](SizeValueType i) {
    typename TOutputImage::IndexType index = region.GetIndex();
    if constexpr (ImageDimension == 3)
    {
      index[2] += IndexValueType(i);
    }
    std::vector<unsigned char> mask(perSlice, 1);
    if (found)
    {
      this->MaskSlice(ImageDimension == 3 ? index[ImageDimension - 1] : 0, mask.data(), acrossSlices ? 1 : units);
    }
    OutputPixelType * out = output->GetBufferPointer() + output->ComputeOffset(index);
    for (size_t p = 0; p < perSlice; ++p)
    {
      out[p] = mask[p] ? m_InsideValue : OutputPixelType{};
    }
  };
  if (acrossSlices)
  {
    // Threads of their own (PlatformMultiThreader), not the pool's: the slices' ITK filters use
    // the pool, which a pool thread waiting for them would deadlock.
    auto threader = PlatformMultiThreader::New();
    threader->SetNumberOfWorkUnits(std::min<ThreadIdType>(units, ThreadIdType(slices)));
    threader->ParallelizeArray(
      0, slices, [&](SizeValueType i) { slice(i); }, nullptr);
    this->UpdateProgress(1.0f);
  }
  else
  {
    ProgressReporter progress(this, 0, slices);
    for (SizeValueType i = 0; i < slices; ++i)
    {
      slice(i);
      progress.CompletedPixel();
    }
  }
}

template <typename TInputImage, typename TOutputImage>
void
SpecimenMaskImageFilter<TInputImage, TOutputImage>::ClassifySlice(IndexValueType z,
                                                                  SpecimenMaskDetail::SlicePixels & px) const
{
  using SpecimenMaskDetail::SlicePixels;
  const TInputImage * input = this->GetInput();
  const auto & largest = input->GetLargestPossibleRegion();
  const long nx = long(largest.GetSize(0)), ny = long(largest.GetSize(1));
  const size_t n = size_t(nx) * size_t(ny);
  const EmbeddingMediumModel & model = *m_MediumModel;
  Functor::RGBToLuv<InputPixelType, Vector<float, 3>> luv;
  luv.SetProfile(m_Profile);
  px.nx = nx;
  px.ny = ny;
  px.cls.assign(n, SlicePixels::Rest);
  px.dark.assign(n, 0);
  px.chromatic.assign(n, 0);
  px.hueU.assign(n, 0.0f);
  px.hueV.assign(n, 0.0f);
  std::vector<Vector<float, 3>> row;
  row.resize(size_t(nx));
  for (long y = 0; y < ny; ++y)
  {
    typename TInputImage::IndexType index = largest.GetIndex();
    index[1] += y;
    if constexpr (ImageDimension == 3)
    {
      index[2] = z;
    }
    luv.Convert(input->GetBufferPointer() + input->ComputeOffset(index), row.data(), row.size());
    for (long x = 0; x < nx; ++x)
    {
      const size_t p = size_t(y * nx + x);
      const double c[3] = { row[size_t(x)][0], row[size_t(x)][1], row[size_t(x)][2] };
      if (!(std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2])) || model.Contains(c))
      {
        px.cls[p] = SlicePixels::Medium;
      }
      const double chroma2 = c[1] * c[1] + c[2] * c[2];
      if (model.framed)
      {
        const double d0 = c[0] - model.frame[0], d1 = c[1] - model.frame[1], d2 = c[2] - model.frame[2];
        // Near the frame's color and gray: dark tissue near black is as dark, but it keeps its
        // hue (chroma at least half its lightness).
        px.dark[p] = d0 * d0 + d1 * d1 + d2 * d2 <= m_FrameDistance * m_FrameDistance &&
                         chroma2 <= 0.25 * std::max(c[0], 4.0) * std::max(c[0], 4.0)
                       ? 1
                       : 0;
      }
      const double chroma = std::sqrt(chroma2);
      px.chromatic[p] = chroma >= m_MinimumChroma && chroma > 0.0 ? 1 : 0;
      if (px.chromatic[p])
      {
        px.hueU[p] = float(c[1] / chroma);
        px.hueV[p] = float(c[2] / chroma);
      }
    }
  }
}

template <typename TInputImage, typename TOutputImage>
void
SpecimenMaskImageFilter<TInputImage, TOutputImage>::MaskSlice(IndexValueType z,
                                                              unsigned char * out,
                                                              ThreadIdType units) const
{
  using namespace SpecimenMaskDetail;
  SlicePixels px;
  this->ClassifySlice(z, px);
  const long nx = px.nx, ny = px.ny;
  const size_t n = px.cls.size();
  if (m_MediumModel->framed)
  {
    MarkFrame(px, units);
  }

  // The rest, opened, in components.
  std::vector<unsigned char> rest(n);
  for (size_t p = 0; p < n; ++p)
  {
    rest[p] = px.cls[p] == SlicePixels::Rest ? 1 : 0;
  }
  using Kernel = FlatStructuringElement<2>;
  Kernel::RadiusType radius;
  radius.Fill(m_OpeningRadius);
  const Kernel box = Kernel::Box(radius);
  SliceImage::Pointer opened = MakeSlice(nx, ny, rest);
  if (m_OpeningRadius > 0)
  {
    // On a 0/1 image the flat grayscale opening is the binary one; for a box ITK runs it with the
    // anchor algorithm, a few operations per pixel whatever the radius.
    auto opening = GrayscaleMorphologicalOpeningImageFilter<SliceImage, SliceImage, Kernel>::New();
    opening->SetNumberOfWorkUnits(units);
    opening->SetInput(opened);
    opening->SetKernel(box);
    opening->Update();
    opened = opening->GetOutput();
    opened->DisconnectPipeline();
  }
  SizeValueType count = 0;
  const auto labels = Label(opened, units, count);
  const uint32_t * l = labels->GetBufferPointer();
  const std::vector<unsigned char> keep =
    KeepSpecimen(px, l, count, m_MinimumMediumOutline, m_MaximumHueDifference, m_MinimumRelativeArea);
  std::vector<unsigned char> specimen(n);
  for (size_t p = 0; p < n; ++p)
  {
    specimen[p] = keep[l[p]];
  }

  // Give back what the opening took from the specimen's outline, then fill its holes.
  SliceImage::Pointer result = MakeSlice(nx, ny, specimen);
  if (m_OpeningRadius > 0)
  {
    auto dilate = GrayscaleDilateImageFilter<SliceImage, SliceImage, Kernel>::New();
    dilate->SetNumberOfWorkUnits(units);
    dilate->SetInput(result);
    dilate->SetKernel(box);
    dilate->Update();
    const unsigned char * grown = dilate->GetOutput()->GetBufferPointer();
    for (size_t p = 0; p < n; ++p)
    {
      specimen[p] = specimen[p] || (grown[p] && rest[p]) ? 1 : 0;
    }
    result = MakeSlice(nx, ny, specimen);
  }
  auto fill = BinaryFillholeImageFilter<SliceImage>::New();
  fill->SetNumberOfWorkUnits(units);
  fill->SetInput(result);
  fill->SetForegroundValue(1);
  fill->SetFullyConnected(false);
  fill->Update();
  std::memcpy(out, fill->GetOutput()->GetBufferPointer(), n);
}

template <typename TInputImage, typename TOutputImage>
void
SpecimenMaskImageFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "MediumModel: " << (m_MediumModel ? m_MediumModel->Describe() : std::string("none")) << std::endl;
  os << indent << "InsideValue: " << static_cast<double>(m_InsideValue) << std::endl;
  os << indent << "FrameDistance: " << m_FrameDistance << std::endl;
  os << indent << "OpeningRadius: " << m_OpeningRadius << std::endl;
  os << indent << "MinimumMediumOutline: " << m_MinimumMediumOutline << std::endl;
  os << indent << "MinimumChroma: " << m_MinimumChroma << std::endl;
  os << indent << "MinimumRelativeArea: " << m_MinimumRelativeArea << std::endl;
  os << indent << "MaximumHueDifference: " << m_MaximumHueDifference << std::endl;
}
} // end namespace itk

#endif
