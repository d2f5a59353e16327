/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkPhotographicPhantomImageSource_hxx
#define itkPhotographicPhantomImageSource_hxx

#include "itkPhotographicPhantomImageSource.h"
#include "itkImageScanlineIterator.h"

#include <algorithm>
#include <limits>
#include <type_traits>

namespace itk
{
namespace PhantomDetail
{
/** A stateless 32-bit hash (the finaliser of MurmurHash3) for per-voxel noise. */
inline uint32_t
Hash(uint32_t h)
{
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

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
void
PhotographicPhantomImageSource<TOutputImage, TLabelImage>::DynamicThreadedGenerateData(
  const OutputImageRegionType & region)
{
  using namespace PhantomDetail;
  using ComponentType = typename OutputImageType::PixelType::ValueType;
  constexpr bool integer = std::is_integral<ComponentType>::value;
  const double scale = integer ? 1.0 : 1.0 / 255.0;
  OutputImageType * output = this->GetOutput();
  LabelImageType * labels = this->GetLabelOutput();
  TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());
  const double bodyWidth = 2.0 * BodyA * double(m_Size[0]) * m_Spacing[0];
  const double period = m_FibrePeriod > 0.0 ? m_FibrePeriod : bodyWidth / 40.0;
  double normals[3][2];
  for (unsigned int m = 0; m < 3; ++m)
  {
    const double t = MuscleAngleDegrees[m] * itk::Math::pi / 180.0;
    normals[m][0] = -std::sin(t); // across the fibres, in the axial plane
    normals[m][1] = std::cos(t);
  }

  // Scanline by scanline with raw pointers; what depends on z only (the swell) once per line.
  const double extentZ = double(m_Size[2]) * m_Spacing[2];
  const uint32_t seedHash = Hash(m_Seed);
  ImageScanlineIterator<OutputImageType> it(output, region);
  const SizeValueType lineLength = region.GetSize(0);
  while (!it.IsAtEnd())
  {
    const typename OutputImageType::IndexType start = it.GetIndex();
    typename OutputImageType::PixelType * out = output->GetBufferPointer() + output->ComputeOffset(start);
    typename LabelImageType::PixelType * lab = labels->GetBufferPointer() + labels->ComputeOffset(start);
    PointType p;
    for (unsigned int k = 1; k < 3; ++k)
    {
      p[k] = m_Origin[k] + double(start[k]) * m_Spacing[k];
    }
    const double swell =
      1.0 + 0.06 * std::cos(itk::Math::pi * ((p[2] - m_Origin[2] + 0.5 * m_Spacing[2]) / extentZ - 0.5));
    const uint32_t hashYZ = uint32_t(start[1]) * 19349663u ^ uint32_t(start[2]) * 83492791u ^ seedHash;
    for (SizeValueType i = 0; i < lineLength; ++i)
    {
      const IndexValueType x = start[0] + IndexValueType(i);
      p[0] = m_Origin[0] + double(x) * m_Spacing[0];
      const uint8_t label = this->LabelAt(p, swell);
      double factor = 1.0;
      if (label >= MuscleA && label <= MuscleC)
      {
        const double * nrm = normals[label - MuscleA];
        factor = 1.0 + 0.15 * std::sin(2.0 * itk::Math::pi * (p[0] * nrm[0] + p[1] * nrm[1]) / period);
      }
      const uint32_t h = Hash(uint32_t(x) * 73856093u ^ hashYZ);
      typename OutputImageType::PixelType value;
      for (unsigned int c = 0; c < 3; ++c)
      {
        const uint32_t hc = Hash(h + c * 0x9e3779b9u);
        const double noise = m_NoiseAmplitude * (double(hc) / double(std::numeric_limits<uint32_t>::max()) * 2.0 - 1.0);
        double v = double(Colors[label][c]) * factor + noise;
        v = std::min(255.0, std::max(0.0, v));
        value[c] = static_cast<ComponentType>(integer ? std::floor(v + 0.5) : v * scale); // v >= 0: lround
      }
      out[i] = value;
      lab[i] = static_cast<typename LabelImageType::PixelType>(label);
    }
    it.NextLine();
  }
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
