/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicPhantomImageSource_hxx
#define itkPhotographicPhantomImageSource_hxx

#include "itkPhotographicPhantomImageSource.h"
#include "itkPhotographicPhantomKernels.h"
#include "itkImageScanlineIterator.h"

#include <algorithm>
#include <utility>
#include <vector>
#include <limits>
#include <type_traits>

namespace itk
{
namespace PhantomDetail
{
struct Ellipse
{
  double cx, cy, ax, ay;
  bool
  Inside(double u, double v) const
  {
    const double a = (u - cx) / ax, b = (v - cy) / ay;
    return a * a + b * b <= 1.0;
  }
};

// The cross-section, in coordinates normalised to the volume's extent (u, v in [-0.5, 0.5]).
constexpr double BodyA = 0.42, BodyB = 0.34, SkinShell = 0.04, FatShell = 0.12;
constexpr double BoneX = 0.0, BoneY = 0.12, BoneMarrowRadius = 0.045, BoneRadius = 0.07;
constexpr Ellipse OrganShape{ -0.15, -0.08, 0.12, 0.09 };
constexpr Ellipse Muscles[3] = { { 0.16, -0.08, 0.10, 0.12 }, { -0.17, 0.14, 0.11, 0.09 }, { 0.17, 0.16, 0.09, 0.10 } };
constexpr double MuscleAngleDegrees[3] = { 0.0, 60.0, 120.0 };
constexpr unsigned char Colors[9][3] = {
  { 40, 80, 185 },   // medium
  { 200, 150, 120 }, // skin
  { 236, 214, 150 }, // fat
  { 150, 42, 36 },   // muscle A
  { 150, 42, 36 },   // muscle B
  { 150, 42, 36 },   // muscle C
  { 236, 228, 208 }, // bone cortex
  { 150, 88, 60 },   // bone marrow
  { 112, 52, 44 }    // organ
};
} // namespace PhantomDetail

template <typename TOutputImage, typename TLabelImage>
RGBPixel<unsigned char>
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::LabelColor(Label label)
{
  const auto i = static_cast<unsigned int>(label) < NumberOfLabels ? static_cast<unsigned int>(label) : 0u;
  return RGBPixel<unsigned char>(PhantomDetail::Colors[i]);
}

template <typename TOutputImage, typename TLabelImage>
void
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::VerifyPreconditions() ITKv5_CONST
{
  Superclass::VerifyPreconditions();
  for (unsigned int k = 0; k < ImageDimension; ++k)
  {
    if (m_Size[k] == 0)
    {
      itkExceptionMacro(<< "Size must be non-zero, got " << m_Size);
    }
    if (!(m_Spacing[k] > 0.0) || !std::isfinite(m_Spacing[k]))
    {
      itkExceptionMacro(<< "Spacing must be finite and positive, got " << m_Spacing);
    }
  }
  if (!(m_NoiseAmplitude >= 0.0) || !std::isfinite(m_NoiseAmplitude))
  {
    itkExceptionMacro(<< "NoiseAmplitude must be finite and >= 0, got " << m_NoiseAmplitude);
  }
  if (!(m_FibrePeriod >= 0.0) || !std::isfinite(m_FibrePeriod))
  {
    itkExceptionMacro(<< "FibrePeriod must be finite and >= 0 (0: automatic), got " << m_FibrePeriod);
  }
}

template <typename TOutputImage, typename TLabelImage>
void
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::GenerateOutputInformation()
{
  OutputImageRegionType region;
  region.SetSize(m_Size);
  for (unsigned int i = 0; i < 2; ++i)
  {
    auto * output = static_cast<ImageBase<ImageDimension> *>(this->ProcessObject::GetOutput(i));
    output->SetLargestPossibleRegion(region);
    output->SetSpacing(m_Spacing);
    output->SetOrigin(m_Origin);
    typename OutputImageType::DirectionType direction;
    direction.SetIdentity();
    output->SetDirection(direction);
  }
}

template <typename TOutputImage, typename TLabelImage>
uint8_t
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::LabelAt(const PointType & p) const
{
  const double extent = double(m_Size[2]) * m_Spacing[2];
  const double n2 = (p[2] - m_Origin[2] + 0.5 * m_Spacing[2]) / extent - 0.5;
  return this->LabelAt(p, 1.0 + 0.06 * std::cos(itk::Math::pi * n2)); // slow change along z
}

template <typename TOutputImage, typename TLabelImage>
uint8_t
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::LabelAt(const PointType & p, double swell) const
{
  using namespace PhantomDetail;
  double n[3];
  for (unsigned int k = 0; k < 3; ++k)
  {
    const double extent = double(m_Size[k]) * m_Spacing[k];
    n[k] = (p[k] - m_Origin[k] + 0.5 * m_Spacing[k]) / extent - 0.5;
  }
  const double u = n[0], v = n[1];
  const double a = u / (BodyA * swell), b = v / (BodyB * swell);
  const double r = std::sqrt(a * a + b * b);
  if (r > 1.0)
  {
    return Medium;
  }
  if (r > 1.0 - SkinShell)
  {
    return Skin;
  }
  if (r > 1.0 - FatShell)
  {
    return Fat;
  }
  const double du = u - BoneX, dv = v - BoneY - 0.02 * n[2];
  const double d = std::sqrt(du * du + dv * dv);
  if (d < BoneMarrowRadius)
  {
    return BoneMarrow;
  }
  if (d < BoneRadius)
  {
    return BoneCortex;
  }
  if (OrganShape.Inside(u, v))
  {
    return Organ;
  }
  for (unsigned int m = 0; m < 3; ++m)
  {
    if (Muscles[m].Inside(u, v))
    {
      return static_cast<uint8_t>(MuscleA + m);
    }
  }
  return Fat;
}

template <typename TOutputImage, typename TLabelImage>
auto
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::MakeLineFrame(const IndexType & start) const -> LineFrame
{
  using namespace PhantomDetail;
  LineFrame f;
  const double bodyWidth = 2.0 * BodyA * double(m_Size[0]) * m_Spacing[0];
  f.period = m_FibrePeriod > 0.0 ? m_FibrePeriod : bodyWidth / 40.0;
  for (unsigned int m = 0; m < 3; ++m)
  {
    const double t = MuscleAngleDegrees[m] * itk::Math::pi / 180.0;
    f.normals[m][0] = -std::sin(t); // across the fibres, in the axial plane
    f.normals[m][1] = std::cos(t);
  }
  for (unsigned int k = 1; k < 3; ++k)
  {
    f.p[k] = m_Origin[k] + double(start[k]) * m_Spacing[k];
  }
  const double extentZ = double(m_Size[2]) * m_Spacing[2];
  f.swell = 1.0 + 0.06 * std::cos(itk::Math::pi * ((f.p[2] - m_Origin[2] + 0.5 * m_Spacing[2]) / extentZ - 0.5));
  f.hashYZ = uint32_t(start[1]) * 19349663u ^ uint32_t(start[2]) * 83492791u ^ Hash(m_Seed);
  return f;
}

template <typename TOutputImage, typename TLabelImage>
auto
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::ColorAt(const LineFrame & f,
                                                                   IndexValueType x,
                                                                   uint8_t label) const -> PixelType
{
  using namespace PhantomDetail;
  using ComponentType = typename PixelType::ValueType;
  double factor = 1.0;
  if (label >= MuscleA && label <= MuscleC)
  {
    const double p0 = m_Origin[0] + double(x) * m_Spacing[0];
    const double * nrm = f.normals[label - MuscleA];
    factor = FibreTexture(p0, f.p[1], nrm, f.period);
  }
  PixelType value;
  for (unsigned int c = 0; c < 3; ++c)
  {
    value[c] = Quantize<ComponentType>(double(Colors[label][c]) * factor + Noise(x, f.hashYZ, c, m_NoiseAmplitude));
  }
  return value;
}

template <typename TOutputImage, typename TLabelImage>
auto
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::VoxelAt(const IndexType & index, uint8_t * label) const
  -> PixelType
{
  const LineFrame f = this->MakeLineFrame(index);
  PointType p;
  p[0] = m_Origin[0] + double(index[0]) * m_Spacing[0];
  p[1] = f.p[1];
  p[2] = f.p[2];
  const uint8_t l = this->LabelAt(p, f.swell);
  if (label)
  {
    *label = l;
  }
  return this->ColorAt(f, index[0], l);
}

template <typename TOutputImage, typename TLabelImage>
void
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::LineLabels(const LineFrame & f,
                                                                      IndexValueType x0,
                                                                      SizeValueType length,
                                                                      uint8_t * labels) const
{
  using namespace PhantomDetail;
  PointType p;
  p[1] = f.p[1];
  p[2] = f.p[2];
  auto exact = [&](IndexValueType x) {
    p[0] = m_Origin[0] + double(x) * m_Spacing[0];
    return this->LabelAt(p, f.swell);
  };
  // Along a line the label is a step function of x: it changes only where the line crosses one
  // of the phantom's conics (body, skin and fat shells, bone, organ, muscles), at most 16 points
  // found in closed form below. Voxels within Margin of a crossing are labelled by LabelAt
  // itself; every run between them has one label, taken from LabelAt at one of its voxels. The
  // closed form is only a guide, so this is exact whenever positions along x are resolved to far
  // better than a voxel, which the precondition checks; otherwise every voxel is evaluated.
  const double extent0 = double(m_Size[0]) * m_Spacing[0];
  const double span = std::abs(m_Origin[0]) + (std::abs(double(x0)) + double(length)) * m_Spacing[0];
  if (!(span * 1e-9 < m_Spacing[0]) || length < 64)
  {
    for (SizeValueType i = 0; i < length; ++i)
    {
      labels[i] = exact(x0 + IndexValueType(i));
    }
    return;
  }
  double crossings[16];
  unsigned int count = 0;
  auto cross = [&](double center, double halfWidthSquared) { // |u - center| = sqrt(halfWidthSquared)
    if (halfWidthSquared > 0.0)
    {
      const double w = std::sqrt(halfWidthSquared);
      crossings[count++] = center - w;
      crossings[count++] = center + w;
    }
  };
  const double extent1 = double(m_Size[1]) * m_Spacing[1];
  const double extent2 = double(m_Size[2]) * m_Spacing[2];
  const double v = (f.p[1] - m_Origin[1] + 0.5 * m_Spacing[1]) / extent1 - 0.5;
  const double n2 = (f.p[2] - m_Origin[2] + 0.5 * m_Spacing[2]) / extent2 - 0.5;
  const double b = v / (BodyB * f.swell), A = BodyA * f.swell;
  for (const double t : { 1.0, 1.0 - SkinShell, 1.0 - FatShell })
  {
    cross(0.0, A * A * (t * t - b * b));
  }
  const double dv = v - BoneY - 0.02 * n2;
  for (const double radius : { BoneMarrowRadius, BoneRadius })
  {
    cross(BoneX, radius * radius - dv * dv);
  }
  for (const Ellipse & e : { OrganShape, Muscles[0], Muscles[1], Muscles[2] })
  {
    const double bb = (v - e.cy) / e.ay;
    cross(e.cx, e.ax * e.ax * (1.0 - bb * bb));
  }
  // u = (x + 1/2) spacing / extent - 1/2, so x = (u + 1/2) extent / spacing - 1/2.
  constexpr IndexValueType Margin = 1;
  const IndexValueType last = x0 + IndexValueType(length) - 1;
  std::pair<IndexValueType, IndexValueType> windows[16]; // [first, second], empty if second < first
  for (unsigned int k = 0; k < count; ++k)
  {
    const double x = (crossings[k] + 0.5) * extent0 / m_Spacing[0] - 0.5;
    const double lo = std::max(double(x0), std::min(double(last) + 1.0, std::floor(x) - double(Margin)));
    const double hi = std::max(double(x0) - 1.0, std::min(double(last), std::ceil(x) + double(Margin)));
    windows[k] = { IndexValueType(lo), IndexValueType(hi) };
  }
  std::sort(windows, windows + count);
  IndexValueType x = x0;                // every voxel before x is labelled
  auto fill = [&](IndexValueType end) { // the run [x, end) has one label
    if (end > x)
    {
      const uint8_t l = exact(x + (end - x) / 2);
      std::fill(labels + (x - x0), labels + (end - x0), l);
      x = end;
    }
  };
  for (unsigned int k = 0; k < count; ++k)
  {
    if (windows[k].second < windows[k].first)
    {
      continue; // outside the line
    }
    fill(windows[k].first);
    for (; x <= windows[k].second; ++x)
    {
      labels[x - x0] = exact(x);
    }
  }
  fill(last + 1);
}

template <typename TOutputImage, typename TLabelImage>
void
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::DynamicThreadedGenerateData(
  const OutputImageRegionType & region)
{
  using namespace PhantomDetail;
  using ComponentType = typename PixelType::ValueType;
  static_assert(sizeof(PixelType) == 3 * sizeof(ComponentType), "an RGB pixel is three packed components");
  OutputImageType * output = this->GetOutput();
  LabelImageType * labels = this->GetLabelOutput();
  const SizeValueType lineLength = region.GetSize(0);
  std::vector<uint8_t> lineLabels(lineLength);
  std::vector<double> texture(lineLength);
  std::vector<double> color[3];
  std::vector<ComponentType> channels[3];
  for (unsigned int c = 0; c < 3; ++c)
  {
    color[c].resize(lineLength);
    channels[c].resize(lineLength);
  }
  // What the kernel's arguments share across lines; the rest is set per line.
  const LineFrame first = this->MakeLineFrame(region.GetIndex());
  PhantomLineArgs<ComponentType, typename LabelImageType::PixelType> args{};
  args.labels = lineLabels.data();
  args.n = lineLength;
  args.origin0 = m_Origin[0];
  args.spacing0 = m_Spacing[0];
  args.period = first.period;
  args.normals = first.normals;
  args.firstMuscle = MuscleA;
  args.lastMuscle = MuscleC;
  args.colors = Colors;
  args.amplitude = m_NoiseAmplitude;
  args.texture = texture.data();
  for (unsigned int c = 0; c < 3; ++c)
  {
    args.color[c] = color[c].data();
    args.channel[c] = channels[c].data();
  }
  ImageScanlineIterator<OutputImageType> it(output, region);
  while (!it.IsAtEnd())
  {
    const IndexType start = it.GetIndex();
    PixelType * out = output->GetBufferPointer() + output->ComputeOffset(start);
    typename LabelImageType::PixelType * lab = labels->GetBufferPointer() + labels->ComputeOffset(start);
    const LineFrame frame = this->MakeLineFrame(start);
    this->LineLabels(frame, start[0], lineLength, lineLabels.data());
    args.x0 = start[0];
    args.p1 = frame.p[1];
    args.hashYZ = frame.hashYZ;
    args.rgb = reinterpret_cast<ComponentType *>(out); // RGBPixel: three packed components
    args.labelOut = lab;
    // The same operations as ColorAt, voxel for voxel.
    ColorVolumeMath::Dispatch<PhantomLine>(&args);
    it.NextLine();
  }
  TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());
  progress.Completed(region.GetNumberOfPixels());
}

template <typename TOutputImage, typename TLabelImage>
void
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Size: " << m_Size << std::endl;
  os << indent << "Spacing: " << m_Spacing << std::endl;
  os << indent << "Origin: " << m_Origin << std::endl;
  os << indent << "Seed: " << m_Seed << std::endl;
  os << indent << "NoiseAmplitude: " << m_NoiseAmplitude << std::endl;
  os << indent << "FibrePeriod: " << m_FibrePeriod << std::endl;
}

} // end namespace itk

#endif
