/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeRayCastImageFilter_hxx
#define itkColorVolumeRayCastImageFilter_hxx

#include "itkColorVolumeRayCastImageFilter.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageScanlineIterator.h"
#include "itkTotalProgressReporter.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <type_traits>
#if defined(__SSE__)
#  include <xmmintrin.h>
#endif

namespace itk
{
namespace RayCastDetail
{
inline double
Dot(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline void
Cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
inline double
Normalize(double a[3])
{
  const double n = std::sqrt(Dot(a, a));
  if (n > 0.0)
  {
    a[0] /= n;
    a[1] /= n;
    a[2] /= n;
  }
  return n;
}
inline void
MatVec(const double m[3][3], const double v[3], double out[3])
{
  for (int r = 0; r < 3; ++r)
  {
    out[r] = m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2];
  }
}
/** Clips [t0, t1] to the slab lo <= o + t d <= hi of one axis (\a inverse = 1 / d); false when
 * empty. Axis-parallel rays (d = 0) are inside or outside as a whole: no division by zero. */
inline bool
ClipSlab(double o, double d, double inverse, double lo, double hi, double & t0, double & t1)
{
  if (d == 0.0)
  {
    return o >= lo && o <= hi;
  }
  double a = (lo - o) * inverse;
  double b = (hi - o) * inverse;
  if (a > b)
  {
    std::swap(a, b);
  }
  t0 = std::max(t0, a);
  t1 = std::min(t1, b);
  return t0 <= t1;
}
/** 1 - (1 - alpha)^(2^k) for |k| <= 4 without exp or log, and without cancellation: squaring is
 * 1 - (1 - b)^2 = b (2 - b); a square root is 1 - sqrt(1 - b) = b / (1 + sqrt(1 - b)). For steps of
 * 1/16 ... 16 opacity unit distances (2 ... 1/2 samples per voxel and the 1/16-voxel reference). */
inline float
CorrectOpacityPowerOfTwo(float alpha, int k)
{
  float b = alpha;
  for (; k > 0; --k)
  {
    b = b * (2.0f - b);
  }
  for (; k < 0; ++k)
  {
    b = b / (1.0f + std::sqrt(1.0f - b));
  }
  return b;
}

/** A ray parallel to index axis \a axis (RenderPixel's sub-sampled rays): its cell and fractions
 * along the other two axes are fixed, hence the four records of each voxel plane it crosses
 * (\a base + plane * planeStride + offsets) and their bilinear weights. The plane coordinate at
 * ray parameter t is origin + t slope (padded coordinates, below \a planes). */
struct FaceRay
{
  const uint16_t * base{ nullptr };
  size_t planeStride{ 0 };
  size_t offsets[4]{ 0, 0, 0, 0 };
  float weights[4]{ 0.0f, 0.0f, 0.0f, 0.0f };
  double origin{ 0.0 };
  double slope{ 0.0 };
  double planes{ 0.0 };
  int axis{ 0 };
  int minor[2]{ 0, 0 };               // the other two axes
  long cell[2]{ 0, 0 };               // the ray's cell along them
  const uint16_t * across{ nullptr }; // base of the ray one tile to the right (prefetch), or null
};

/** Four floats (GCC/Clang vector extension) and their square roots (SSE where there is SSE). */
using Float4 = float __attribute__((vector_size(16)));
using Float8 = float __attribute__((vector_size(32)));
ITK_COLORVOLUME_ALWAYS_INLINE Float4
Sqrt4(Float4 x)
{
#if defined(__SSE__)
  return _mm_sqrt_ps(x);
#else
  return Float4{ std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3]) };
#endif
}

/** The k with l / d0 = 2^k (within rounding) for |k| <= 4, else 0 and false. */
inline bool
PowerOfTwoExponent(double lengthOverUnit, int & k)
{
  for (k = -4; k <= 4; ++k)
  {
    if (std::abs(lengthOverUnit - std::ldexp(1.0, k)) <= 1e-12 * std::ldexp(1.0, k))
    {
      return true;
    }
  }
  k = 0;
  return false;
}

/** Opacity for a segment of length l: 1 - (1 - alpha)^(l / d0), stably. */
inline double
CorrectOpacity(double alpha, double lengthOverUnit)
{
  if (alpha >= 1.0)
  {
    return 1.0;
  }
  return -std::expm1(lengthOverUnit * std::log1p(-alpha));
}
/** \a x (finite, |x| < 65520) as an IEEE binary16, rounded to nearest even, subnormals included
 * (branch-free, so that a loop over many values vectorises). */
inline uint16_t
FloatToHalf(float x)
{
  uint32_t f;
  std::memcpy(&f, &x, sizeof(f));
  const uint32_t sign = (f >> 16) & 0x8000u;
  f &= 0x7fffffffu;
  float magnitude;
  std::memcpy(&magnitude, &f, sizeof(f));
  // Below 2^-14 the half is subnormal: adding 0.5 leaves its 10-bit significand, rounded by the
  // float addition, in the low bits.
  const float shifted = magnitude + 0.5f;
  uint32_t shiftedBits;
  std::memcpy(&shiftedBits, &shifted, sizeof(shiftedBits));
  const uint32_t subnormal = shiftedBits - 0x3f000000u;
  // Otherwise rebias the exponent (127 -> 15) and round the 13 dropped bits to nearest even.
  const uint32_t normal = (f + 0xc8000fffu + ((f >> 13) & 1u)) >> 13;
  return static_cast<uint16_t>((f < 0x38800000u ? subnormal : normal) | sign);
}

/** The binary16 \a h as a float (exact; finite halves). */
inline float
HalfToFloat(uint16_t h)
{
  const uint32_t magnitude = uint32_t(h & 0x7fffu) << 13;
  float f;
  std::memcpy(&f, &magnitude, sizeof(f));
  f *= 0x1p112f; // the exponent rebiased, subnormal halves normalised exactly
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof(bits));
  bits |= uint32_t(h & 0x8000u) << 16;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}


/** Eight binary16 values at \a p as floats: one F16C instruction where VF16C (the caller is
 * compiled for AVX2 or AVX-512, which imply F16C: inline assembly, since the F16C intrinsics
 * cannot be inlined through the untargeted template code), otherwise the portable HalfToFloat
 * per lane. Both are exact, so every instruction set renders the same floats. */
template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
HalvesToFloats(const uint16_t * p, Float8 & v)
{
  using Half8 = uint16_t __attribute__((vector_size(16)));
  using UInt8 = uint32_t __attribute__((vector_size(32))); // unsigned: the sign shifts into bit 31
  Half8 h;
  std::memcpy(&h, p, sizeof(h));
#if ITK_COLORVOLUME_DISPATCH
  if constexpr (VF16C)
  {
#  if defined(__clang__)
    // Clang checks the operand sizes before inlining, in the untargeted template: two 128-bit
    // conversions of four halves each.
    using Float4 = float __attribute__((vector_size(16)));
    Float4 low, high;
    const Half8 upper = __builtin_shufflevector(h, h, 4, 5, 6, 7, 4, 5, 6, 7);
    __asm__("vcvtph2ps %1, %0" : "=x"(low) : "x"(h));
    __asm__("vcvtph2ps %1, %0" : "=x"(high) : "x"(upper));
    v = __builtin_shufflevector(low, high, 0, 1, 2, 3, 4, 5, 6, 7);
#  else
    __asm__("vcvtph2ps %1, %0" : "=x"(v) : "x"(h));
#  endif
    return;
  }
#endif
  const UInt8 i = __builtin_convertvector(h, UInt8);
  const UInt8 magnitude = (i & 0x7fffu) << 13;
  std::memcpy(&v, &magnitude, sizeof(v));
  v *= 0x1p112f;
  UInt8 bits;
  std::memcpy(&bits, &v, sizeof(bits));
  bits |= (i & 0x8000u) << 16;
  std::memcpy(&v, &bits, sizeof(v));
}
} // namespace RayCastDetail

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::ColorVolumeRayCastImageFilter()
{
  this->AddRequiredInputName("OpacityImage", 1);
  this->DynamicMultiThreadingOn();
  this->ThreaderUpdateProgressOff();
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::SetView(ViewEnum view)
{
  VectorType d, u;
  switch (view)
  {
    case ViewEnum::Anterior:
      d = MakeVector(0, 1, 0), u = MakeVector(0, 0, 1);
      break;
    case ViewEnum::Posterior:
      d = MakeVector(0, -1, 0), u = MakeVector(0, 0, 1);
      break;
    case ViewEnum::Left: // the camera at the patient's left (+x), looking toward the right
      d = MakeVector(-1, 0, 0), u = MakeVector(0, 0, 1);
      break;
    case ViewEnum::Right:
      d = MakeVector(1, 0, 0), u = MakeVector(0, 0, 1);
      break;
    case ViewEnum::Superior:
      d = MakeVector(0, 0, -1), u = MakeVector(0, -1, 0);
      break;
    case ViewEnum::Inferior:
      d = MakeVector(0, 0, 1), u = MakeVector(0, -1, 0);
      break;
  }
  this->SetViewDirection(d);
  this->SetViewUp(u);
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::VerifyPreconditions() ITKv5_CONST
{
  Superclass::VerifyPreconditions();
  const auto finite3 = [](const VectorType & v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
  };
  const double dn = m_ViewDirection.GetNorm();
  if (!finite3(m_ViewDirection) || !(dn > 0.0))
  {
    itkExceptionMacro(<< "ViewDirection must be a finite, non-zero vector, got " << m_ViewDirection);
  }
  const double un = m_ViewUp.GetNorm();
  if (!finite3(m_ViewUp) || !(un > 0.0) || std::abs(m_ViewDirection * m_ViewUp) >= (1.0 - 1e-9) * dn * un)
  {
    itkExceptionMacro(<< "ViewUp must be finite, non-zero and not parallel to ViewDirection " << m_ViewDirection
                      << ", got " << m_ViewUp);
  }
  if (!m_Headlight && (!finite3(m_LightDirection) || !(m_LightDirection.GetNorm() > 0.0)))
  {
    itkExceptionMacro(<< "LightDirection must be a finite, non-zero vector, got " << m_LightDirection);
  }
  const auto check = [this](const char * name, double value, bool ok) {
    if (!ok)
    {
      itkExceptionMacro(<< name << " is out of range: " << value);
    }
  };
  check("SampleDistance (mm, > 0, or 0 for the smallest spacing)",
        m_SampleDistance,
        std::isfinite(m_SampleDistance) && m_SampleDistance >= 0.0);
  check("OpacityUnitDistance (mm, > 0, or 0 for the smallest spacing)",
        m_OpacityUnitDistance,
        std::isfinite(m_OpacityUnitDistance) && m_OpacityUnitDistance >= 0.0);
  check("EarlyRayTerminationThreshold (in (0, 1])",
        m_EarlyRayTerminationThreshold,
        m_EarlyRayTerminationThreshold > 0.0 && m_EarlyRayTerminationThreshold <= 1.0);
  check("Zoom (> 0)", m_Zoom, std::isfinite(m_Zoom) && m_Zoom > 0.0);
  check("ViewAngle (degrees, in (0, 180))", m_ViewAngle, m_ViewAngle > 0.0 && m_ViewAngle < 180.0);
  check("CameraDistance (mm, >= 0)", m_CameraDistance, std::isfinite(m_CameraDistance) && m_CameraDistance >= 0.0);
  check("AmbientCoefficient", m_AmbientCoefficient, std::isfinite(m_AmbientCoefficient));
  check("DiffuseCoefficient", m_DiffuseCoefficient, std::isfinite(m_DiffuseCoefficient));
  check("SpecularCoefficient", m_SpecularCoefficient, std::isfinite(m_SpecularCoefficient));
  check("SpecularPower (>= 0)", m_SpecularPower, std::isfinite(m_SpecularPower) && m_SpecularPower >= 0.0);
  for (unsigned int c = 0; c < 4; ++c)
  {
    check("Background component", m_Background[c], std::isfinite(m_Background[c]));
  }
  if (m_OutputSize[0] == 0 || m_OutputSize[1] == 0)
  {
    itkExceptionMacro(<< "OutputSize must be non-zero, got " << m_OutputSize);
  }
  if (m_ClipPlanes.size() > MaximumNumberOfClipPlanes)
  {
    itkExceptionMacro(<< "at most " << MaximumNumberOfClipPlanes << " clip planes, got " << m_ClipPlanes.size());
  }
  for (const auto & plane : m_ClipPlanes)
  {
    if (!finite3(plane.normal) || !(plane.normal.GetNorm() > 0.0))
    {
      itkExceptionMacro(<< "a clip plane's normal must be finite and non-zero, got " << plane.normal);
    }
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::VerifyInputInformation() ITKv5_CONST
{
  const ColorImageType * color = this->GetInput();
  const OpacityImageType * opacity = this->GetOpacityImage();
  if (color->GetLargestPossibleRegion().GetNumberOfPixels() == 0)
  {
    itkExceptionMacro(<< "the color image is empty (size " << color->GetLargestPossibleRegion().GetSize() << ")");
  }
  if (color->GetLargestPossibleRegion().GetSize() != opacity->GetLargestPossibleRegion().GetSize())
  {
    itkExceptionMacro(<< "color image size " << color->GetLargestPossibleRegion().GetSize()
                      << " differs from OpacityImage size " << opacity->GetLargestPossibleRegion().GetSize());
  }
  if (color->GetLargestPossibleRegion().GetIndex() != opacity->GetLargestPossibleRegion().GetIndex())
  {
    itkExceptionMacro(<< "color image start index " << color->GetLargestPossibleRegion().GetIndex()
                      << " differs from OpacityImage start index " << opacity->GetLargestPossibleRegion().GetIndex());
  }
  const double tolerance = 1e-6;
  for (unsigned int k = 0; k < 3; ++k)
  {
    const double s = color->GetSpacing()[k];
    if (!(std::abs(s - opacity->GetSpacing()[k]) <= tolerance * std::abs(s)))
    {
      itkExceptionMacro(<< "color image spacing " << color->GetSpacing() << " differs from OpacityImage spacing "
                        << opacity->GetSpacing());
    }
    if (!(s > 0.0) || !std::isfinite(s))
    {
      itkExceptionMacro(<< "spacing must be finite and positive, got " << color->GetSpacing());
    }
    // A sample distance far below the voxel size only costs time (1e-9 mm would never finish).
    if (m_SampleDistance > 0.0 && m_SampleDistance * MaximumSamplesPerVoxel < s)
    {
      itkExceptionMacro(<< "SampleDistance " << m_SampleDistance << " mm is more than " << MaximumSamplesPerVoxel
                        << " samples per voxel of spacing " << s << " mm");
    }
    if (!(std::abs(color->GetOrigin()[k] - opacity->GetOrigin()[k]) <= tolerance * std::max(1.0, s)))
    {
      itkExceptionMacro(<< "color image origin " << color->GetOrigin() << " differs from OpacityImage origin "
                        << opacity->GetOrigin());
    }
    for (unsigned int j = 0; j < 3; ++j)
    {
      if (!(std::abs(color->GetDirection()(k, j) - opacity->GetDirection()(k, j)) <= tolerance))
      {
        itkExceptionMacro(<< "color image direction " << color->GetDirection()
                          << " differs from OpacityImage direction " << opacity->GetDirection());
      }
    }
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
auto
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::ComputeRenderRegion() const -> RegionType
{
  const ColorImageType * color = this->GetInput();
  const RegionType largest = color->GetLargestPossibleRegion();
  RegionType region = largest;
  if (m_UseCropRegion)
  {
    region = m_CropRegion;
    if (!region.Crop(largest))
    {
      itkExceptionMacro(<< "CropRegion " << m_CropRegion << " does not overlap the volume " << largest);
    }
  }
  else if (m_UseCropBox)
  {
    ContinuousIndex<double, 3> a, b;
    color->TransformPhysicalPointToContinuousIndex(m_CropBoxCorners[0], a);
    color->TransformPhysicalPointToContinuousIndex(m_CropBoxCorners[1], b);
    typename RegionType::IndexType lo, hi;
    for (unsigned int k = 0; k < 3; ++k)
    {
      lo[k] = static_cast<IndexValueType>(std::ceil(std::min(a[k], b[k]) - 1e-9));
      hi[k] = static_cast<IndexValueType>(std::floor(std::max(a[k], b[k]) + 1e-9));
      const IndexValueType first = largest.GetIndex(k);
      const IndexValueType last = first + static_cast<IndexValueType>(largest.GetSize(k)) - 1;
      lo[k] = std::max(lo[k], first);
      hi[k] = std::min(hi[k], last);
      if (hi[k] < lo[k])
      {
        itkExceptionMacro(<< "crop box from " << m_CropBoxCorners[0] << " to " << m_CropBoxCorners[1]
                          << " misses the volume (axis " << k << ")");
      }
    }
    region.SetIndex(lo);
    for (unsigned int k = 0; k < 3; ++k)
    {
      region.SetSize(k, static_cast<SizeValueType>(hi[k] - lo[k] + 1));
    }
  }
  return region;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::ComputeCamera()
{
  using namespace RayCastDetail;
  const ColorImageType * color = this->GetInput();
  const RegionType largest = color->GetLargestPossibleRegion();
  m_RenderRegion = this->ComputeRenderRegion();

  // Continuous index, relative to the largest region's start, to physical: origin + D S p.
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      m_IndexToPhysical[r][c] = color->GetDirection()(r, c) * color->GetSpacing()[c];
    }
  }
  typename ColorImageType::PointType origin;
  color->TransformIndexToPhysicalPoint(largest.GetIndex(), origin);
  for (unsigned int k = 0; k < 3; ++k)
  {
    m_Origin[k] = origin[k];
  }
  const auto & inv = color->GetInverseDirection();
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      m_PhysicalToIndex[r][c] = inv(r, c) / color->GetSpacing()[r];
    }
  }
  for (unsigned int k = 0; k < 3; ++k)
  {
    m_Lo[k] = m_RenderRegion.GetIndex(k) - largest.GetIndex(k);
    m_Hi[k] = m_Lo[k] + static_cast<long>(m_RenderRegion.GetSize(k)) - 1;
    m_VolumeHi[k] = static_cast<long>(largest.GetSize(k)) - 1;
  }

  // Camera frame: forward, right = forward x up, up = right x forward.
  for (unsigned int k = 0; k < 3; ++k)
  {
    m_Forward[k] = m_ViewDirection[k];
    m_Up[k] = m_ViewUp[k];
  }
  Normalize(m_Forward);
  Cross(m_Forward, m_Up, m_Right);
  Normalize(m_Right);
  Cross(m_Right, m_Forward, m_Up);

  // The framed box: the whole volume's voxel centres (a crop or a cut-away keeps the camera), and
  // its bounding sphere.
  double corners[8][3];
  double center[3] = { 0, 0, 0 };
  for (int c = 0; c < 8; ++c)
  {
    const double p[3] = { double((c & 1) ? m_VolumeHi[0] : 0),
                          double((c & 2) ? m_VolumeHi[1] : 0),
                          double((c & 4) ? m_VolumeHi[2] : 0) };
    MatVec(m_IndexToPhysical, p, corners[c]);
    for (int k = 0; k < 3; ++k)
    {
      corners[c][k] += m_Origin[k];
      center[k] += corners[c][k] / 8.0;
    }
  }
  double focal[3] = { center[0], center[1], center[2] };
  if (m_UseFocalPoint)
  {
    for (int k = 0; k < 3; ++k)
    {
      focal[k] = m_FocalPoint[k];
    }
  }
  double radius = 0, hx = 0, hy = 0;
  for (int c = 0; c < 8; ++c)
  {
    const double rel[3] = { corners[c][0] - focal[0], corners[c][1] - focal[1], corners[c][2] - focal[2] };
    radius = std::max(radius, std::sqrt(Dot(rel, rel)));
    hx = std::max(hx, std::abs(Dot(rel, m_Right)));
    hy = std::max(hy, std::abs(Dot(rel, m_Up)));
  }
  radius = std::max(radius, 1e-6);
  const double W = double(m_OutputSize[0]), H = double(m_OutputSize[1]);
  double distance = m_CameraDistance;
  if (m_Projection == ProjectionEnum::Orthographic)
  {
    if (!(distance > 0.0))
    {
      distance = 1.01 * radius + 1e-3;
    }
    m_PixelSize = 1.05 * std::max({ 2.0 * hx / W, 2.0 * hy / H, 1e-9 }) / m_Zoom;
  }
  else
  {
    const double half = 0.5 * m_ViewAngle * itk::Math::pi / 180.0;
    if (!(distance > 0.0))
    {
      distance = 1.05 * radius / std::sin(half);
    }
    m_PixelSize = 2.0 * std::tan(half) / H / m_Zoom;
  }
  for (int k = 0; k < 3; ++k)
  {
    m_Eye[k] = focal[k] - distance * m_Forward[k];
  }

  // Sampling.
  double smallest = std::min({ color->GetSpacing()[0], color->GetSpacing()[1], color->GetSpacing()[2] });
  m_Step = m_SampleDistance > 0.0 ? m_SampleDistance : smallest;
  m_UnitDistance = m_OpacityUnitDistance > 0.0 ? m_OpacityUnitDistance : smallest;
  m_PowerOfTwoSteps = RayCastDetail::PowerOfTwoExponent(m_Step / m_UnitDistance, m_StepPower);

  // Light.
  if (m_Headlight)
  {
    for (int k = 0; k < 3; ++k)
    {
      m_LightTowards[k] = -m_Forward[k];
    }
  }
  else
  {
    for (int k = 0; k < 3; ++k)
    {
      m_LightTowards[k] = -m_LightDirection[k];
    }
    Normalize(m_LightTowards);
  }
  const double lightStep[3] = { m_LightTowards[0] * m_Step, m_LightTowards[1] * m_Step, m_LightTowards[2] * m_Step };
  MatVec(m_PhysicalToIndex, lightStep, m_LightIndexStep);

  // One pixel and one tile to the right, in index space (RenderTiles, RenderPixel): exact for
  // orthographic views, what the prefetching needs for perspective ones.
  const double pixelRight[3] = { m_PixelSize * m_Right[0], m_PixelSize * m_Right[1], m_PixelSize * m_Right[2] };
  double pixelAcross[3];
  MatVec(m_PhysicalToIndex, pixelRight, pixelAcross);
  for (int k = 0; k < 3; ++k)
  {
    m_TileAcross[k] = double(TileSize) * pixelAcross[k];
  }
  // Where a pixel step moves along the records' rows by at most a voxel, neighbouring rays share
  // 64-byte lines (four 16-byte records): every fourth ray fetching the next tile's records is
  // enough (fetching from every ray cost more than it saved); otherwise each ray needs its own.
  m_FetchEvery =
    std::abs(pixelAcross[1]) < 0.25 && std::abs(pixelAcross[2]) < 0.25 && std::abs(pixelAcross[0]) <= 1.0 ? 4 : 1;

  // Clip planes in index space: n . (M p + o - q) >= 0  <=>  (M^T n) . p + n . (o - q) >= 0.
  m_NumberOfIndexPlanes = static_cast<unsigned int>(m_ClipPlanes.size());
  for (unsigned int i = 0; i < m_NumberOfIndexPlanes; ++i)
  {
    const ClipPlane & plane = m_ClipPlanes[i];
    double n[3] = { plane.normal[0], plane.normal[1], plane.normal[2] };
    Normalize(n);
    for (int c = 0; c < 3; ++c)
    {
      m_IndexPlanes[i][c] =
        m_IndexToPhysical[0][c] * n[0] + m_IndexToPhysical[1][c] * n[1] + m_IndexToPhysical[2][c] * n[2];
    }
    m_IndexPlanes[i][3] = n[0] * (m_Origin[0] - plane.point[0]) + n[1] * (m_Origin[1] - plane.point[1]) +
                          n[2] * (m_Origin[2] - plane.point[2]);
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::GenerateOutputInformation()
{
  // No call to the superclass: the 2-D output geometry is the camera's image plane.
  OutputImageType * output = this->GetOutput();
  this->ComputeCamera();
  typename OutputImageType::RegionType region;
  region.SetSize(m_OutputSize);
  output->SetLargestPossibleRegion(region);
  typename OutputImageType::SpacingType spacing;
  spacing.Fill(m_PixelSize);
  output->SetSpacing(spacing);
  typename OutputImageType::PointType origin;
  origin[0] = -0.5 * (double(m_OutputSize[0]) - 1.0) * m_PixelSize;
  origin[1] = -0.5 * (double(m_OutputSize[1]) - 1.0) * m_PixelSize;
  output->SetOrigin(origin);
  output->SetNumberOfComponentsPerPixel(4);
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::GenerateInputRequestedRegion()
{
  ColorVolumeDetail::VerifyInputNotEmpty(this);
  // Only the rendered region of either input is read (rays need nothing else).
  auto * color = const_cast<ColorImageType *>(this->GetInput());
  auto * opacity = const_cast<OpacityImageType *>(this->GetOpacityImage());
  const RegionType region = this->ComputeRenderRegion();
  if (color)
  {
    color->SetRequestedRegion(region);
  }
  if (opacity)
  {
    opacity->SetRequestedRegion(region);
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::BeforeThreadedGenerateData()
{
  this->ComputeCamera();
  const ColorImageType * color = this->GetInput();
  const OpacityImageType * opacity = this->GetOpacityImage();
  const unsigned int recordSize = m_Shading ? 8u : 4u;
  const long sx = m_Hi[0] - m_Lo[0] + 1, sy = m_Hi[1] - m_Lo[1] + 1, sz = m_Hi[2] - m_Lo[2] + 1;
  m_Padded[0] = sx + VoxelPadLow + VoxelPadHigh;
  m_Padded[1] = sy + VoxelPadLow + VoxelPadHigh;
  m_Padded[2] = sz + VoxelPadLow + VoxelPadHigh;
  m_RecordSize = recordSize;
  if (m_VoxelsColorTime == color->GetMTime() && m_VoxelsOpacityTime == opacity->GetMTime() &&
      m_VoxelsColorBuffer == color->GetBufferPointer() && m_VoxelsOpacityBuffer == opacity->GetBufferPointer() &&
      m_VoxelsRegion == m_RenderRegion && m_VoxelsRecordSize == recordSize &&
      !(recordSize == 4 ? m_PremultipliedVoxels.empty() : m_Voxels.empty()))
  {
    return; // same voxels: only the camera, lighting or sampling changed
  }
  m_Voxels.clear(); // invalid until complete
  m_PremultipliedVoxels.clear();
  m_VoxelsRecordSize = 0;

  const long px = m_Padded[0], py = m_Padded[1], pz = m_Padded[2];
  const size_t records = size_t(px) * size_t(py) * size_t(pz);
  // 16-bit records: alpha and the color as unsigned fractions of 65535 (of m_ColorScale for the
  // color; 8-bit color exactly, as c * 257), the gradient channels offset by 32768. The color is
  // not premultiplied (its precision would then fall with alpha); interpolation weights each
  // corner's color by its alpha. An empty record (the padding) is alpha = color = 0, gradient 0.
  std::vector<uint16_t, ColorVolumeDetail::HugePageAllocator<uint16_t>> voxels(records * recordSize, uint16_t(0));
  if (recordSize == 8)
  {
    for (size_t i = 0; i < records; ++i)
    {
      voxels[8 * i + 4] = voxels[8 * i + 5] = voxels[8 * i + 6] = uint16_t(GradientOffset);
    }
  }
  constexpr bool integerColor = std::is_integral<ColorComponentType>::value;
  MultiThreaderBase * threader = this->GetMultiThreader();
  uint16_t * out = voxels.data();
  const auto colorRow = [&](long y, long z) {
    typename ColorImageType::IndexType index;
    index[0] = m_Lo[0];
    index[1] = m_Lo[1] + y;
    index[2] = m_Lo[2] + z;
    return color->GetBufferPointer() + color->ComputeOffset(index);
  };
  // The color's scale: 1 for integer color (read as c / max); for float color the largest
  // finite component, at least 1, so that every color fits the 16-bit range.
  float colorMax = 1.0f;
  if constexpr (!integerColor)
  {
    std::vector<float> rowMax(size_t(sz), 1.0f);
    threader->ParallelizeArray(
      0,
      SizeValueType(sz),
      [&](SizeValueType z) {
        float m = 1.0f;
        for (long y = 0; y < sy; ++y)
        {
          const ColorPixelType * c = colorRow(y, long(z));
          for (long x = 0; x < sx; ++x)
          {
            for (unsigned int k = 0; k < 3; ++k)
            {
              const float v = static_cast<float>(c[x][k]);
              m = (std::isfinite(v) && v > m) ? v : m;
            }
          }
        }
        rowMax[z] = m;
      },
      nullptr);
    colorMax = *std::max_element(rowMax.begin(), rowMax.end());
  }
  m_ColorScale = colorMax;
  const float colorToUnit =
    integerColor ? 1.0f / float(std::numeric_limits<ColorComponentType>::max()) : 1.0f / colorMax;

  // The records of the render region, slice by slice in parallel, from the inputs' buffers.
  threader->ParallelizeArray(
    0,
    SizeValueType(sz),
    [&](SizeValueType z) {
      for (long y = 0; y < sy; ++y)
      {
        typename ColorImageType::IndexType index;
        index[0] = m_Lo[0];
        index[1] = m_Lo[1] + y;
        index[2] = m_Lo[2] + long(z);
        const ColorPixelType * c = colorRow(y, long(z));
        const typename OpacityImageType::PixelType * o = opacity->GetBufferPointer() + opacity->ComputeOffset(index);
        uint16_t * r =
          out + ((size_t(z + VoxelPadLow) * size_t(py) + size_t(y + VoxelPadLow)) * size_t(px) + size_t(VoxelPadLow)) *
                  recordSize;
        for (long x = 0; x < sx; ++x, r += recordSize)
        {
          float a = static_cast<float>(o[x]);
          a = (a > 0.0f) ? (a < 1.0f ? a : 1.0f) : 0.0f; // NaN and negatives: transparent
          r[0] = uint16_t(std::lround(a * 65535.0f));
          for (unsigned int k = 0; k < 3; ++k)
          {
            if constexpr (integerColor && sizeof(ColorComponentType) == 1)
            {
              r[1 + k] = uint16_t(257u * unsigned(c[x][k])); // c / 255 exactly
            }
            else
            {
              const float raw = static_cast<float>(c[x][k]);
              float v = raw * colorToUnit;
              v = std::isfinite(raw) ? (v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f) : 0.0f; // NaN, Inf, negatives: 0
              r[1 + k] = uint16_t(std::lround(v * 65535.0f));
            }
          }
        }
      }
    },
    nullptr);

  if (m_Shading)
  {
    // Half central differences of the zero-padded opacity (nonzero only within one voxel of the
    // render region: padded indices 1 ... s + 2), in units of 1/65535, truncated toward 0.
    const size_t strideY = size_t(px) * recordSize, strideZ = size_t(px) * size_t(py) * recordSize;
    const auto half = [](int d) { return uint16_t(GradientOffset + d / 2); };
    threader->ParallelizeArray(
      1,
      SizeValueType(sz + 3),
      [&](SizeValueType z) {
        for (long y = 1; y <= sy + 2; ++y)
        {
          uint16_t * r = out + (size_t(z) * size_t(py) + size_t(y)) * size_t(px) * recordSize;
          for (long x = 1; x <= sx + 2; ++x)
          {
            uint16_t * v = r + size_t(x) * recordSize;
            v[4] = half(int(v[recordSize]) - int(v[-long(recordSize)]));
            v[5] = half(int(v[strideY]) - int(v[-long(strideY)]));
            v[6] = half(int(v[strideZ]) - int(v[-long(strideZ)]));
          }
        }
      },
      nullptr);
  }

  // Empty-space skipping: a block of 8^3 cells is empty when every voxel it touches (its 8^3 voxels
  // and the next one along each axis, the trilinear support) has opacity 0.
  m_BlockCount[0] = (sx + 7) / 8;
  m_BlockCount[1] = (sy + 7) / 8;
  m_BlockCount[2] = (sz + 7) / 8;
  m_BlockOccupied.assign(size_t(m_BlockCount[0] * m_BlockCount[1] * m_BlockCount[2]), 0);
  threader->ParallelizeArray(
    0,
    SizeValueType(m_BlockCount[2]),
    [&](SizeValueType bz) {
      for (long by = 0; by < m_BlockCount[1]; ++by)
      {
        for (long bx = 0; bx < m_BlockCount[0]; ++bx)
        {
          bool occupied = false;
          for (long z = 8 * long(bz); z <= std::min(8 * long(bz) + 8, sz - 1) && !occupied; ++z)
          {
            for (long y = 8 * by; y <= std::min(8 * by + 8, sy - 1) && !occupied; ++y)
            {
              const uint16_t * r =
                out + ((size_t(z + VoxelPadLow) * size_t(py) + size_t(y + VoxelPadLow)) * size_t(px) + VoxelPadLow) *
                        recordSize;
              for (long x = 8 * bx; x <= std::min(8 * bx + 8, sx - 1); ++x)
              {
                occupied = occupied || r[size_t(x) * recordSize] != 0;
              }
            }
          }
          m_BlockOccupied[size_t((long(bz) * m_BlockCount[1] + by) * m_BlockCount[0] + bx)] = occupied ? 1 : 0;
        }
      }
    },
    nullptr);

  if (recordSize == 8)
  {
    // With shading the records become half floats (the same 16 bytes), times HalfScale: alpha,
    // alpha-weighted color, the normal, and what alpha's half leaves (alpha = the sum of the first
    // and last channels, to 2^-22 instead of a half's 2^-11: Beer-Lambert needs it). Interpolation
    // is then one conversion and one multiply-add per corner, as for float records, at half
    // their size.
    // The gradient is kept as the normal in physical space, -(physical-to-index)^T g for the index
    // space half differences g (alpha per voxel), first scaled so that it stays finite in float
    // at any spacing (|normal| <= HalfScale / 2), then made a unit vector times HalfScale.
    float normalMatrix[3][3];
    double largestRow = 1.0;
    for (int r = 0; r < 3; ++r)
    {
      double row = 0.0;
      for (int c = 0; c < 3; ++c)
      {
        normalMatrix[r][c] = static_cast<float>(-m_PhysicalToIndex[c][r]);
        row += std::abs(m_PhysicalToIndex[c][r]);
      }
      largestRow = std::max(largestRow, row);
    }
    const float normalScale = static_cast<float>(double(HalfScale) / largestRow); // |normal| <= HalfScale / 2
    threader->ParallelizeArray(
      0,
      SizeValueType(pz),
      [&](SizeValueType z) {
        const size_t first = size_t(z) * size_t(px) * size_t(py), last = first + size_t(px) * size_t(py);
        constexpr float unit = 1.0f / 65535.0f;
        for (size_t i = first; i < last; ++i)
        {
          uint16_t * r = out + 8 * i;
          const float g[3] = { float(int(r[4]) - GradientOffset) * unit,
                               float(int(r[5]) - GradientOffset) * unit,
                               float(int(r[6]) - GradientOffset) * unit };
          float n[3];
          for (int k = 0; k < 3; ++k)
          {
            n[k] = (normalMatrix[k][0] * g[0] + normalMatrix[k][1] * g[1] + normalMatrix[k][2] * g[2]) * normalScale;
          }
          // Kept as the unit normal (times HalfScale), or 0 where the gradient vanishes: the samples
          // interpolate unit normals, so that the lit term varies as smoothly along a ray as the
          // color does (see RenderPixel).
          const float norm2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
          const float toUnit = norm2 > 0.0f ? HalfScale / std::sqrt(norm2) : 0.0f;
          for (int k = 0; k < 3; ++k)
          {
            n[k] *= toUnit;
          }
          const float a = float(r[0]) * unit;
          const uint16_t alphaHigh = RayCastDetail::FloatToHalf(a * HalfScale);
          const float values[7] = { a * (float(r[1]) * unit) * HalfScale,
                                    a * (float(r[2]) * unit) * HalfScale,
                                    a * (float(r[3]) * unit) * HalfScale,
                                    n[0],
                                    n[1],
                                    n[2],
                                    a * HalfScale - RayCastDetail::HalfToFloat(alphaHigh) }; // exact
          r[0] = alphaHigh;
          for (unsigned int k = 0; k < 7; ++k)
          {
            r[1 + k] = RayCastDetail::FloatToHalf(values[k]);
          }
        }
      },
      nullptr);
  }
  if (recordSize == 4)
  {
    // Without shading the records are kept as float alpha and alpha-weighted color (16 bytes per
    // voxel, from the same 16-bit values): interpolation is then one multiply-add per corner.
    std::vector<float, ColorVolumeDetail::HugePageAllocator<float>> premultiplied(records * 4);
    float * f = premultiplied.data();
    threader->ParallelizeArray(
      0,
      SizeValueType(pz),
      [&](SizeValueType z) {
        const size_t first = size_t(z) * size_t(px) * size_t(py), last = first + size_t(px) * size_t(py);
        for (size_t i = first; i < last; ++i)
        {
          const float a = float(out[4 * i]) * (1.0f / 65535.0f);
          f[4 * i] = a;
          for (unsigned int k = 1; k < 4; ++k)
          {
            f[4 * i + k] = a * (float(out[4 * i + k]) * (1.0f / 65535.0f));
          }
        }
      },
      nullptr);
    m_PremultipliedVoxels.swap(premultiplied);
    decltype(voxels)().swap(voxels);
  }
  m_Voxels.swap(voxels);
  m_VoxelsColorTime = color->GetMTime();
  m_VoxelsOpacityTime = opacity->GetMTime();
  m_VoxelsColorBuffer = color->GetBufferPointer();
  m_VoxelsOpacityBuffer = opacity->GetBufferPointer();
  m_VoxelsRegion = m_RenderRegion;
  m_VoxelsRecordSize = recordSize;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <unsigned int VChannels, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::InterpolateCell(const long cell[3],
                                                                                         const float f[3],
                                                                                         float result[VChannels]) const
{
  static_assert(VChannels == 1 || VChannels == 4 || VChannels == 8, "1, 4 or 8 channels");
  using F4 = float __attribute__((vector_size(16)));
  using F8 = RayCastDetail::Float8;
  const size_t R = m_RecordSize;
  const size_t sy = size_t(m_Padded[0]) * R, sz = size_t(m_Padded[0]) * size_t(m_Padded[1]) * R;
  const size_t first = size_t(cell[2]) * sz + size_t(cell[1]) * sy + size_t(cell[0]) * R;
  const float gx = 1.0f - f[0], gy = 1.0f - f[1], gz = 1.0f - f[2];
  const float w[8] = { gx * gy * gz,   f[0] * gy * gz,   gx * f[1] * gz,   f[0] * f[1] * gz,
                       gx * gy * f[2], f[0] * gy * f[2], gx * f[1] * f[2], f[0] * f[1] * f[2] };
  const size_t offsets[8] = { 0, R, sy, sy + R, sz, sz + R, sz + sy, sz + sy + R };
  if constexpr (VChannels == 1)
  {
    // The half-float alpha of the shading records (shadows): its two parts.
    const uint16_t * base = m_Voxels.data() + first;
    float a = 0.0f;
    for (int c = 0; c < 8; ++c)
    {
      a += w[c] * (RayCastDetail::HalfToFloat(base[offsets[c]]) + RayCastDetail::HalfToFloat(base[offsets[c] + 7]));
    }
    result[0] = a;
    return a > 0.0f;
  }
  else if constexpr (VChannels == 4)
  {
    // Float records: alpha and the alpha-weighted color. The two corners along x are adjacent
    // (32 bytes): one 8-float load per row, the four rows weighted by their (y, z) weights and
    // summed as a tree, then by (1 - fx, fx) and the halves added (half the loads and
    // multiplies of one corner at a time, and a shorter chain of additions).
    const float * fbase = m_PremultipliedVoxels.data() + first;
    const float wyz[4] = { gy * gz, f[1] * gz, gy * f[2], f[1] * f[2] };
    F8 row[4];
    for (int j = 0; j < 4; ++j)
    {
      std::memcpy(&row[j], fbase + offsets[2 * j], sizeof(F8));
    }
    const F8 wx = { gx, gx, gx, gx, f[0], f[0], f[0], f[0] };
    const F8 sum = wx * ((wyz[0] * row[0] + wyz[1] * row[1]) + (wyz[2] * row[2] + wyz[3] * row[3]));
    const F4 acc = F4{ sum[0], sum[1], sum[2], sum[3] } + F4{ sum[4], sum[5], sum[6], sum[7] };
    std::memcpy(result, &acc, sizeof(acc));
    return acc[0] > 0.0f;
  }
  else
  {
    // Half-float records: alpha, the alpha-weighted color, the normal and the rest of alpha;
    // out: alpha (both parts), the alpha-weighted color, the normal.
    const uint16_t * base = m_Voxels.data() + first;
    F8 acc = { 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f };
    for (int c = 0; c < 8; ++c)
    {
      F8 v;
      RayCastDetail::HalvesToFloats<VF16C>(base + offsets[c], v);
      acc += w[c] * v;
    }
    acc[0] += acc[7];
    std::memcpy(result, &acc, sizeof(acc));
    return acc[0] > 0.0f;
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <unsigned int VChannels>
ITK_COLORVOLUME_ALWAYS_INLINE bool
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::Interpolate(const double p[3],
                                                                                     float result[VChannels]) const
{
  long cell[3];
  float f[3];
  for (int k = 0; k < 3; ++k)
  {
    const double q = p[k] - double(m_Lo[k] - VoxelPadLow); // padded coordinate
    if (!(q >= 0.0 && q < double(m_Padded[k] - 1)))
    {
      // Every corner is at least two voxels outside the render region (or p is NaN): all zero.
      for (unsigned int c = 0; c < VChannels; ++c)
      {
        result[c] = 0.0f;
      }
      return false;
    }
    cell[k] = static_cast<long>(q);
    f[k] = static_cast<float>(q - double(cell[k]));
  }
  return this->InterpolateCell<VChannels>(cell, f, result);
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
bool
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::InsideClipPlanes(const double p[3]) const
{
  for (unsigned int i = 0; i < m_NumberOfIndexPlanes; ++i)
  {
    const double * q = m_IndexPlanes[i];
    if (q[0] * p[0] + q[1] * p[1] + q[2] * p[2] + q[3] < 0.0)
    {
      return false;
    }
  }
  return true;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
double
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::ShadowTransmittance(const double p[3]) const
{
  double transmittance = 1.0;
  const double stepOverUnit = m_Step / m_UnitDistance;
  for (int k = 1;; ++k)
  {
    const double q[3] = { p[0] + k * m_LightIndexStep[0],
                          p[1] + k * m_LightIndexStep[1],
                          p[2] + k * m_LightIndexStep[2] };
    bool inside = true;
    for (int a = 0; a < 3; ++a)
    {
      inside = inside && q[a] >= double(m_Lo[a] - 1) && q[a] <= double(m_Hi[a] + 1) && q[a] >= 0.0 &&
               q[a] <= double(m_VolumeHi[a]);
    }
    if (!inside)
    {
      break;
    }
    if (!InsideClipPlanes(q))
    {
      continue; // cut away: casts no shadow
    }
    float sample[1];
    Interpolate<1>(q, sample);
    const double alpha = double(sample[0]) * (1.0 / double(HalfScale));
    if (alpha > 0.0)
    {
      transmittance *= 1.0 - RayCastDetail::CorrectOpacity(alpha, stepOverUnit);
      if (transmittance < 1e-4)
      {
        return 0.0;
      }
    }
  }
  return transmittance;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::FacePlane(const RayCastDetail::FaceRay & face,
                                                                                   long plane,
                                                                                   float out[8]) const
{
  using F8 = RayCastDetail::Float8;
  const uint16_t * p = face.base + size_t(plane) * face.planeStride;
  F8 acc = { 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f };
  for (int c = 0; c < 4; ++c)
  {
    F8 v;
    RayCastDetail::HalvesToFloats<VF16C>(p + face.offsets[c], v);
    acc += face.weights[c] * v;
  }
  acc[0] += acc[7];
  std::memcpy(out, &acc, sizeof(acc));
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::FaceSample(const RayCastDetail::FaceRay & face,
                                                                                    const double o[3],
                                                                                    const double d[3],
                                                                                    const double lo[3],
                                                                                    const double cellLimit[3],
                                                                                    double t,
                                                                                    float out[8]) const
{
  const double q = face.origin + t * face.slope;
  const double plane = std::round(q);
  if (face.base && std::abs(q - plane) <= 1e-6 && plane >= 0.0 && plane < face.planes)
  {
    this->template FacePlane<VF16C>(face, static_cast<long>(plane), out);
  }
  else
  {
    this->template SampleAt<VF16C>(o, d, lo, cellLimit, face.axis, t, out);
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::SampleAt(const double o[3],
                                                                                  const double d[3],
                                                                                  const double lo[3],
                                                                                  const double cellLimit[3],
                                                                                  int axis,
                                                                                  double t,
                                                                                  float out[8]) const
{
  long cell[3];
  float f[3];
  for (int a = 0; a < 3; ++a)
  {
    const double q = o[a] + t * d[a] - lo[a];
    if (!(q >= 0.0 && q < cellLimit[a]))
    {
      std::fill(out, out + 8, 0.0f);
      return;
    }
    cell[a] = static_cast<long>(q);
    f[a] = static_cast<float>(q - double(cell[a]));
  }
  // On a voxel plane of \a axis (to rounding: the ends of whole segments are): the bilinear
  // interpolation in that plane, four records instead of eight.
  const double q = o[axis] + t * d[axis] - lo[axis];
  const double plane = std::round(q);
  if (std::abs(q - plane) <= 1e-6 && plane < cellLimit[axis])
  {
    const size_t R = m_RecordSize;
    const size_t stride[3] = { R, size_t(m_Padded[0]) * R, size_t(m_Padded[0]) * size_t(m_Padded[1]) * R };
    const int a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;
    cell[axis] = static_cast<long>(plane);
    const size_t first = size_t(cell[0]) * stride[0] + size_t(cell[1]) * stride[1] + size_t(cell[2]) * stride[2];
    const float g1 = 1.0f - f[a1], g2 = 1.0f - f[a2];
    const float w[4] = { g1 * g2, f[a1] * g2, g1 * f[a2], f[a1] * f[a2] };
    const size_t offsets[4] = { 0, stride[a1], stride[a2], stride[a1] + stride[a2] };
    using F8 = RayCastDetail::Float8;
    const uint16_t * base = m_Voxels.data() + first;
    F8 acc = { 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f };
    for (int c = 0; c < 4; ++c)
    {
      F8 v;
      RayCastDetail::HalvesToFloats<VF16C>(base + offsets[c], v);
      acc += w[c] * v;
    }
    acc[0] += acc[7];
    std::memcpy(out, &acc, sizeof(acc));
    return;
  }
  this->template InterpolateCell<8, VF16C>(cell, f, out);
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE bool
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::CompositeSubSamples(const float s0[8],
                                                                                             const float s1[8],
                                                                                             bool powerOfTwo,
                                                                                             int partPower,
                                                                                             double partOverUnit,
                                                                                             const float light[3],
                                                                                             float ambient,
                                                                                             float diffuseK,
                                                                                             float colorScale,
                                                                                             float threshold,
                                                                                             float C[3],
                                                                                             float & A)
{
  static_assert(SubSamples == 4, "four lanes");
  using RayCastDetail::Float4;
  const Float4 ones = { 1.0f, 1.0f, 1.0f, 1.0f };
  // The parts' middles; lane j is part j, front to back. Between the ends every record channel is
  // s0 + (s1 - s0) u.
  const Float4 u = { 0.125f, 0.375f, 0.625f, 0.875f };
  const auto at = [&](int c) -> Float4 { return s0[c] + (s1[c] - s0[c]) * u; };
  const Float4 alphaRecord = at(0);
  const Float4 nx = at(4), ny = at(5), nz = at(6);
  // The lit term of RenderPixel: max(0, n . l) + 1 - |n| for the interpolated unit normals n.
  Float4 m = RayCastDetail::Sqrt4(nx * nx + ny * ny + nz * nz) * (1.0f / HalfScale);
  m = m < 1.0f ? m : ones;
  Float4 cosine = (nx * light[0] + ny * light[1] + nz * light[2]) * (1.0f / HalfScale);
  cosine = cosine > 0.0f ? cosine : Float4{};
  const Float4 lit = ambient + diffuseK * ((1.0f - m) + cosine);
  Float4 alpha = alphaRecord * (1.0f / HalfScale);
  const auto clamped = alpha >= 1.0f;
  alpha = clamped ? ones : alpha;
  // a: each part's opacity; ratio = a / alpha (record units), which takes the alpha-weighted color
  // to the part's color times its opacity (0 where alpha is 0: such a part adds nothing).
  Float4 a, ratio;
  if (powerOfTwo && partPower < 0)
  {
    // 1 - (1 - b)^(2^-n) = b / ((1 + s_1) ... (1 + s_n)), s_1 = sqrt(1 - b), s_i+1 = sqrt(s_i):
    // CorrectOpacityPowerOfTwo's n square-root steps, whose divisions telescope (1 - b / (1 + s)
    // = s), without cancellation. So a / alpha is one division, and alpha's cancels.
    Float4 root = RayCastDetail::Sqrt4(1.0f - alpha);
    Float4 product = 1.0f + root;
    if (partPower == -2)
    {
      product *= 1.0f + RayCastDetail::Sqrt4(root); // one sample per voxel
    }
    else
    {
      for (int n = partPower + 1; n < 0; ++n)
      {
        root = RayCastDetail::Sqrt4(root);
        product *= 1.0f + root;
      }
    }
    const Float4 divisor = clamped ? alphaRecord : HalfScale * product; // clamped: a = 1
    ratio = alphaRecord > 0.0f ? ones / divisor : Float4{};
    a = alphaRecord * ratio;
  }
  else
  {
    for (int j = 0; j < 4; ++j)
    {
      a[j] = powerOfTwo ? RayCastDetail::CorrectOpacityPowerOfTwo(alpha[j], partPower)
                        : static_cast<float>(RayCastDetail::CorrectOpacity(double(alpha[j]), partOverUnit));
      ratio[j] = alphaRecord[j] > 0.0f ? a[j] / alphaRecord[j] : 0.0f;
    }
  }
  // Transmittance through the parts in front of each part (exclusive products), and all four.
  const Float4 keep = 1.0f - a;
  const float t1 = keep[0], t2 = t1 * keep[1], t3 = t2 * keep[2], t4 = t3 * keep[3];
  const float front = 1.0f - A;
  // Part j adds front T_j ratio_j lit_j colorScale (alpha-weighted color at u_j): with the color
  // linear in u, the sum is the start's color times the weights' sum plus the color's change times
  // their first moment (two sums instead of three channels of four parts).
  const Float4 weight = (front * colorScale) * (Float4{ 1.0f, t1, t2, t3 } * (ratio * lit));
  const Float4 moment = weight * u;
  const float sum0 = (weight[0] + weight[1]) + (weight[2] + weight[3]);
  const float sum1 = (moment[0] + moment[1]) + (moment[2] + moment[3]);
  for (int c = 0; c < 3; ++c)
  {
    C[c] += s0[1 + c] * sum0 + (s1[1 + c] - s0[1 + c]) * sum1;
  }
  A += front * (1.0f - t4);
  if (A >= threshold)
  {
    // Completed with the color of the last part with material, as RenderPixel completes a ray.
    int last = 3;
    while (last > 0 && !(alphaRecord[last] > 0.0f))
    {
      --last;
    }
    const float rest = (1.0f - A) * colorScale * ratio[last] * lit[last] / a[last];
    for (int c = 0; c < 3; ++c)
    {
      C[c] += rest * (s0[1 + c] + (s1[1 + c] - s0[1 + c]) * u[last]);
    }
    A = 1.0f;
    return true;
  }
  return false;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <bool VShading, bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::RenderPixel(const Index<2> & pixel,
                                                                                     float rgba[4],
                                                                                     bool fetchAcross) const
{
  using namespace RayCastDetail;
  rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0.0f;
  const double x = (double(pixel[0]) - 0.5 * (double(m_OutputSize[0]) - 1.0)) * m_PixelSize;
  const double y = (0.5 * (double(m_OutputSize[1]) - 1.0) - double(pixel[1])) * m_PixelSize;
  double origin[3], dir[3];
  if (m_Projection == ProjectionEnum::Orthographic)
  {
    for (int k = 0; k < 3; ++k)
    {
      origin[k] = m_Eye[k] + x * m_Right[k] + y * m_Up[k];
      dir[k] = m_Forward[k];
    }
  }
  else
  {
    for (int k = 0; k < 3; ++k)
    {
      origin[k] = m_Eye[k];
      dir[k] = m_Forward[k] + x * m_Right[k] + y * m_Up[k];
    }
    Normalize(dir);
  }
  // The ray in continuous index space: p(t) = o + t d, t in mm along the ray.
  double o[3], d[3];
  const double rel[3] = { origin[0] - m_Origin[0], origin[1] - m_Origin[1], origin[2] - m_Origin[2] };
  MatVec(m_PhysicalToIndex, rel, o);
  MatVec(m_PhysicalToIndex, dir, d);
  // 1 / d: the slab clips and the block exits multiply (three divisions per ray, not fifteen).
  const double inv[3] = { d[0] != 0.0 ? 1.0 / d[0] : 0.0,
                          d[1] != 0.0 ? 1.0 / d[1] : 0.0,
                          d[2] != 0.0 ? 1.0 / d[2] : 0.0 };

  // D: the ray inside the volume, in front of the eye and inside every clip plane.
  double t0 = 0.0, t1 = std::numeric_limits<double>::max();
  for (int k = 0; k < 3; ++k)
  {
    if (!ClipSlab(o[k], d[k], inv[k], 0.0, double(m_VolumeHi[k]), t0, t1))
    {
      return;
    }
  }
  for (unsigned int i = 0; i < m_NumberOfIndexPlanes; ++i)
  {
    const double * q = m_IndexPlanes[i];
    const double a = q[0] * o[0] + q[1] * o[1] + q[2] * o[2] + q[3];
    const double b = q[0] * d[0] + q[1] * d[1] + q[2] * d[2];
    if (b == 0.0)
    {
      if (a < 0.0)
      {
        return;
      }
    }
    else if (b > 0.0)
    {
      t0 = std::max(t0, -a / b);
    }
    else
    {
      t1 = std::min(t1, -a / b);
    }
  }
  if (!(t0 < t1))
  {
    return;
  }
  // R: where opacity can be non-zero (the render region and its one-voxel trilinear apron).
  double r0 = t0, r1 = t1;
  for (int k = 0; k < 3; ++k)
  {
    if (!ClipSlab(o[k], d[k], inv[k], double(m_Lo[k] - 1), double(m_Hi[k] + 1), r0, r1))
    {
      return;
    }
  }

  const double step = m_Step;
  const double inverseStep = 1.0 / step;
  // Sub-sampled segments (shading without shadows or specular, a ray parallel to an index axis,
  // a whole number of segments per voxel along it): the segments' ends are moved onto the voxel
  // planes (the ray's origin shifted along it by less than a voxel), so that every segment lies
  // in one cell, where the trilinear interpolant is linear along the ray: the records at the two
  // ends (the end of one segment is the start of the next) give the records anywhere between
  // them exactly, and the segment is composited as SubSamples samples (see below).
  bool subSampled = false;
  long segmentsPerVoxel = 0; // of a sub-sampled ray
  int sliceAxis = 0;
  if (VShading && !m_Shadows && m_SpecularCoefficient == 0.0)
  {
    int & major = sliceAxis;
    for (int a = 1; a < 3; ++a)
    {
      major = std::abs(d[a]) > std::abs(d[major]) ? a : major;
    }
    const double along = std::abs(d[major]);
    bool axial = along > 0.0;
    for (int a = 0; a < 3; ++a)
    {
      axial = axial && (a == major || std::abs(d[a]) <= 1e-9 * along);
    }
    const double perVoxel = 1.0 / (along * step); // segments per voxel along the ray
    const double whole = std::round(perVoxel);
    if (axial && whole >= 1.0 && std::abs(perVoxel - whole) <= 1e-9 * perVoxel)
    {
      const double shift = (std::round(o[major]) - o[major]) / d[major];
      for (int a = 0; a < 3; ++a)
      {
        o[a] += shift * d[a];
      }
      t0 -= shift;
      t1 -= shift;
      r0 -= shift;
      r1 -= shift;
      subSampled = true;
      segmentsPerVoxel = static_cast<long>(whole);
    }
  }
  const float threshold = static_cast<float>(m_EarlyRayTerminationThreshold);
  const bool terminate = m_EarlyRayTerminationThreshold < 1.0;
  // Shading in float: the records' normal channels are the physical unit normal (the opacity's
  // gradient negated, pointing toward decreasing opacity) times HalfScale, or 0.
  const float light[3] = { float(m_LightTowards[0]), float(m_LightTowards[1]), float(m_LightTowards[2]) };
  float half[3] = { 0.0f, 0.0f, 0.0f };
  if (VShading && m_SpecularCoefficient != 0.0)
  {
    double halfway[3] = { m_LightTowards[0] - dir[0], m_LightTowards[1] - dir[1], m_LightTowards[2] - dir[2] };
    Normalize(halfway);
    for (int c = 0; c < 3; ++c)
    {
      half[c] = float(halfway[c]);
    }
  }
  const float normThreshold = 1e-6f * HalfScale; // below it no specular direction (|n| < 1e-6)
  const float ambient = float(m_AmbientCoefficient), diffuseK = float(m_DiffuseCoefficient);
  const float specularK = float(m_SpecularCoefficient), specularPower = float(m_SpecularPower);
  const float colorScale = m_ColorScale;
  // Of the records' alpha: half floats times HalfScale with shading, float without.
  constexpr float alphaUnit = VShading ? 1.0f / HalfScale : 1.0f;
  // Whole segments all have the length of one step: their opacity correction is one exponent,
  // and for steps of 2^k unit distances (1/16 ... 16) k squarings or square roots.
  const double stepOverUnit = step / m_UnitDistance;
  const bool powerOfTwoSteps = m_PowerOfTwoSteps; // whole segments of 2^m_StepPower unit distances
  const int stepPower = m_StepPower;
  const bool unitSteps = powerOfTwoSteps && stepPower == 0;
  const float stepExponent = static_cast<float>(stepOverUnit);
  const double lo[3] = { double(m_Lo[0] - VoxelPadLow), double(m_Lo[1] - VoxelPadLow), double(m_Lo[2] - VoxelPadLow) };
  const double cellLimit[3] = { double(m_Padded[0] - 1), double(m_Padded[1] - 1), double(m_Padded[2] - 1) };

  // Prefetching pays where the ray crosses rows or slices (a quarter voxel or more per sample);
  // along x the next records are in the same or the next line.
  const bool prefetch = std::abs(d[1]) * step >= 0.25 || std::abs(d[2]) * step >= 0.25;
  float C[3] = { 0.0f, 0.0f, 0.0f };
  float A = 0.0f;
  const long kFirst = static_cast<long>(std::floor(r0 / step));
  const long kLast = static_cast<long>(std::floor(r1 / step));
  long blockCheckFrom = kFirst; // samples before it lie in an occupied block already looked up
  // Segments k with kWholeFirst <= k <= kWholeLast lie inside D (a sample or two to spare for
  // rounding): their samples sit at (k + 1/2) step, in padded coordinates base + k stepAxis, one
  // multiply-add per axis. The others are clipped to D.
  const long kWholeFirst = static_cast<long>(std::floor(t0 / step)) + 1;
  const long kWholeLast = static_cast<long>(std::floor(t1 / step)) - 2;
  const double base[3] = { o[0] + 0.5 * step * d[0] - lo[0],
                           o[1] + 0.5 * step * d[1] - lo[1],
                           o[2] + 0.5 * step * d[2] - lo[2] };
  const double stepAxis[3] = { step * d[0], step * d[1], step * d[2] };
  // Sub-sampled segments: the records at the start of the next segment (the end of the last one),
  // at ray parameter startAt (NaN: none yet).
  alignas(32) float records[2][8];
  float * start = records[0];
  float * end = records[1];
  double startAt = std::numeric_limits<double>::quiet_NaN();
  // The ray parallel to axis sliceAxis keeps its cell and fractions along the other two: the
  // four records of a plane and their bilinear weights are fixed for the ray.
  RayCastDetail::FaceRay face;
  face.axis = sliceAxis;
  face.origin = o[sliceAxis] - lo[sliceAxis];
  face.slope = d[sliceAxis];
  face.planes = cellLimit[sliceAxis];
  if (subSampled)
  {
    const size_t R = m_RecordSize;
    const size_t stride[3] = { R, size_t(m_Padded[0]) * R, size_t(m_Padded[0]) * size_t(m_Padded[1]) * R };
    const int a1 = sliceAxis == 0 ? 1 : 0, a2 = sliceAxis == 2 ? 1 : 2;
    const double middle = 0.5 * (std::max(r0, t0) + std::min(r1, t1));
    const double q1 = o[a1] + middle * d[a1] - lo[a1], q2 = o[a2] + middle * d[a2] - lo[a2];
    if (q1 >= 0.0 && q1 < cellLimit[a1] && q2 >= 0.0 && q2 < cellLimit[a2])
    {
      const long c1 = static_cast<long>(q1), c2 = static_cast<long>(q2);
      const float f1 = static_cast<float>(q1 - double(c1)), f2 = static_cast<float>(q2 - double(c2));
      const float g1 = 1.0f - f1, g2 = 1.0f - f2;
      face.weights[0] = g1 * g2;
      face.weights[1] = f1 * g2;
      face.weights[2] = g1 * f2;
      face.weights[3] = f1 * f2;
      face.offsets[1] = stride[a1];
      face.offsets[2] = stride[a2];
      face.offsets[3] = stride[a1] + stride[a2];
      face.planeStride = stride[sliceAxis];
      face.base = m_Voxels.data() + size_t(c1) * stride[a1] + size_t(c2) * stride[a2];
      face.minor[0] = a1;
      face.minor[1] = a2;
      face.cell[0] = c1;
      face.cell[1] = c2;
      const double n1 = q1 + m_TileAcross[a1], n2 = q2 + m_TileAcross[a2];
      if (n1 >= 0.0 && n1 < cellLimit[a1] && n2 >= 0.0 && n2 < cellLimit[a2])
      {
        face.across = m_Voxels.data() + size_t(n1) * stride[a1] + size_t(n2) * stride[a2];
      }
    }
  }
  // (Without face.base the ray's column lies outside the padded records: the loop below finds no
  // sample inside them.)
  if (subSampled && face.base)
  {
    // A ray parallel to an index axis, m whole segments per voxel: segment k lies in the cell
    // between planes plane0 + sigma (k / m) and the next, whose four records each are all it
    // reads; its ends are at (k mod m) / m and (k mod m + 1) / m of the way (for m = 1 the planes).
    const long m = segmentsPerVoxel;
    const long sigma = face.slope > 0.0 ? 1 : -1;
    const long plane0 = std::lround(face.origin);
    const size_t planeBytes = face.planeStride * sizeof(uint16_t), rowBytes = face.offsets[2] * sizeof(uint16_t);
    // Empty-space skipping: the ray's blocks along the other two axes are fixed.
    const long bm1 = (face.cell[0] - VoxelPadLow) >> 3, bm2 = (face.cell[1] - VoxelPadLow) >> 3;
    const bool blocks = m_EmptySpaceSkipping && face.cell[0] >= VoxelPadLow && face.cell[1] >= VoxelPadLow &&
                        bm1 < m_BlockCount[face.minor[0]] && bm2 < m_BlockCount[face.minor[1]];
    long checkFrom = kFirst;
    alignas(32) float planes[2][8]; // the records on the two planes of cell planesOf
    float * nearPlane = planes[0];
    float * farPlane = planes[1];
    long planesOf = std::numeric_limits<long>::min();
    for (long k = kFirst; k <= kLast; ++k)
    {
      if (k < kWholeFirst || k > kWholeLast)
      {
        // A segment clipped to D (or beyond it): its ends wherever they are.
        const double sA = std::max(double(k) * step, t0);
        const double sB = std::min(double(k + 1) * step, t1);
        if (!(sB > sA))
        {
          continue;
        }
        if (!(startAt == sA))
        {
          this->template FaceSample<VF16C>(face, o, d, lo, cellLimit, sA, start);
        }
        this->template FaceSample<VF16C>(face, o, d, lo, cellLimit, sB, end);
        startAt = sB;
        const bool stopped =
          (start[0] > 0.0f || end[0] > 0.0f) && CompositeSubSamples<VF16C>(start,
                                                                           end,
                                                                           false,
                                                                           0,
                                                                           (sB - sA) / (SubSamples * m_UnitDistance),
                                                                           light,
                                                                           ambient,
                                                                           diffuseK,
                                                                           colorScale,
                                                                           terminate ? threshold : 2.0f,
                                                                           C,
                                                                           A);
        std::swap(start, end);
        if (stopped)
        {
          break;
        }
        continue;
      }
      // (whole segments have k >= 0; no division for m = 1, the usual case)
      const long cellK = m == 1 ? k : k / m, part = m == 1 ? 0 : k % m;
      const long pA = plane0 + sigma * cellK, pB = pA + sigma;
      if (blocks && k >= checkFrom)
      {
        const long c = std::min(pA, pB) - VoxelPadLow; // the segment's cell
        const int axis = face.axis;
        if (c >= 0 && (c >> 3) < m_BlockCount[axis])
        {
          long b[3];
          b[axis] = c >> 3;
          b[face.minor[0]] = bm1;
          b[face.minor[1]] = bm2;
          // The first segment whose cell lies in the next block.
          const long next =
            m * (sigma > 0 ? 8 * (b[axis] + 1) + VoxelPadLow - plane0 : plane0 - VoxelPadLow - 8 * b[axis]);
          if (!m_BlockOccupied[size_t((b[2] * m_BlockCount[1] + b[1]) * m_BlockCount[0] + b[0])])
          {
            k = std::max(k, next - 1); // the loop's ++k lands on next
            continue;
          }
          checkFrom = next;
        }
      }
      if (prefetch && fetchAcross && face.across)
      {
        const char * at = reinterpret_cast<const char *>(face.across) + size_t(pB) * planeBytes;
        __builtin_prefetch(at);
        __builtin_prefetch(at + rowBytes);
      }
      const double sA = double(k) * step;
      if (__builtin_expect(m == 1, 1))
      {
        // The segment's ends are its cell's planes (the start, usually, the last segment's end).
        if (!(startAt == sA))
        {
          this->template FacePlane<VF16C>(face, pA, start);
        }
        this->template FacePlane<VF16C>(face, pB, end);
      }
      else
      {
        // m segments per cell: the cell's two planes once, the ends between them.
        if (planesOf != cellK)
        {
          if (planesOf == cellK - 1)
          {
            std::swap(nearPlane, farPlane); // the last cell's far plane is this one's near plane
          }
          else
          {
            this->template FacePlane<VF16C>(face, pA, nearPlane);
          }
          this->template FacePlane<VF16C>(face, pB, farPlane);
          planesOf = cellK;
        }
        const float u0 = float(part) / float(m), u1 = float(part + 1) / float(m);
        for (int c = 0; c < 8; ++c)
        {
          if (!(startAt == sA))
          {
            start[c] = part == 0 ? nearPlane[c] : nearPlane[c] + (farPlane[c] - nearPlane[c]) * u0;
          }
          end[c] = part + 1 == m ? farPlane[c] : nearPlane[c] + (farPlane[c] - nearPlane[c]) * u1;
        }
      }
      startAt = sA + step;
      if (!(start[0] > 0.0f) && !(end[0] > 0.0f))
      {
        std::swap(start, end);
        continue; // alpha >= 0 is linear between the ends: 0 all along
      }
      const bool stopped = CompositeSubSamples<VF16C>(start,
                                                      end,
                                                      powerOfTwoSteps,
                                                      stepPower - 2,
                                                      stepOverUnit / SubSamples,
                                                      light,
                                                      ambient,
                                                      diffuseK,
                                                      colorScale,
                                                      terminate ? threshold : 2.0f,
                                                      C,
                                                      A);
      std::swap(start, end);
      if (stopped)
      {
        break;
      }
    }
    rgba[0] = C[0];
    rgba[1] = C[1];
    rgba[2] = C[2];
    rgba[3] = A;
    return;
  }
  for (long k = kFirst; k <= kLast; ++k)
  {
    const bool whole = k >= kWholeFirst && k <= kWholeLast;
    double length = step;
    double q[3];
    if (whole)
    {
      for (int a = 0; a < 3; ++a)
      {
        q[a] = base[a] + double(k) * stepAxis[a];
      }
    }
    else
    {
      // Segment [k step, (k + 1) step] clipped to D; its sample sits at the middle of what remains.
      const double s0 = std::max(double(k) * step, t0);
      const double s1 = std::min(double(k + 1) * step, t1);
      length = s1 - s0;
      if (!(length > 0.0))
      {
        continue;
      }
      const double t = 0.5 * (s0 + s1);
      for (int a = 0; a < 3; ++a)
      {
        q[a] = o[a] + t * d[a] - lo[a];
      }
    }
    // Padded coordinates: the records' cell and the fractions within it.
    long cell[3];
    float f[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a)
    {
      inside = inside && q[a] >= 0.0 && q[a] < cellLimit[a];
      cell[a] = inside ? static_cast<long>(q[a]) : 0;
      f[a] = static_cast<float>(q[a] - double(cell[a]));
    }
    if (!inside)
    {
      continue; // every corner at least two voxels outside the render region: opacity 0
    }

    if (m_EmptySpaceSkipping && k >= blockCheckFrom)
    {
      const long bx = cell[0] - VoxelPadLow, by = cell[1] - VoxelPadLow, bz = cell[2] - VoxelPadLow;
      if (bx >= 0 && by >= 0 && bz >= 0 && (bx >> 3) < m_BlockCount[0] && (by >> 3) < m_BlockCount[1] &&
          (bz >> 3) < m_BlockCount[2])
      {
        // The first sample whose midpoint may lie beyond the block's exit: every sample before it
        // lies in this block (convex, and this sample is inside it).
        const long b[3] = { bx >> 3, by >> 3, bz >> 3 };
        double exit = std::numeric_limits<double>::max();
        for (int a = 0; a < 3; ++a)
        {
          if (d[a] > 0.0)
          {
            exit = std::min(exit, (double(m_Lo[a] + 8 * (b[a] + 1)) - o[a]) * inv[a]);
          }
          else if (d[a] < 0.0)
          {
            exit = std::min(exit, (double(m_Lo[a] + 8 * b[a]) - o[a]) * inv[a]);
          }
        }
        // A margin far above the rounding of the positions: a sample that close to the face is
        // looked at again.
        const double margin = 1e-9 * (std::abs(exit) + step);
        // (A multiply by 1 / step: its rounding is far below the margin, and the division's
        // latency held up every skip.)
        const long next = static_cast<long>(std::floor((exit - margin) * inverseStep - 0.5)) + 1;
        if (!m_BlockOccupied[size_t((b[2] * m_BlockCount[1] + b[1]) * m_BlockCount[0] + b[0])])
        {
          // Empty: every sample up to the exit has opacity exactly 0.
          if (next > k + 1)
          {
            k = next - 1; // the loop's ++k lands on next
          }
          continue;
        }
        blockCheckFrom = next; // occupied: no need to look again before the exit
      }
    }

    if (prefetch && fetchAcross)
    {
      // The records of this sample's cell for the ray one tile to the right: a ray across rows or
      // slices needs lines of a new row or slice (4 MB away for 512^2) at every sample, which no
      // hardware prefetcher predicts; the rays of this tile find them in cache (fetched by the
      // tile on their left), and this fetches them for the next one, a tile ahead. (Fetching the
      // cell a few samples ahead on the same ray, as before, ran later than that: measured slower.)
      bool ahead = true;
      size_t index[3];
      for (int a = 0; a < 3; ++a)
      {
        const double qa = q[a] + m_TileAcross[a];
        ahead = ahead && qa >= 0.0 && qa < cellLimit[a];
        index[a] = ahead ? static_cast<size_t>(qa) : 0;
      }
      if (ahead)
      {
        const uintptr_t records = VShading ? reinterpret_cast<uintptr_t>(m_Voxels.data())
                                           : reinterpret_cast<uintptr_t>(m_PremultipliedVoxels.data());
        constexpr size_t RecordBytes = 16; // either record: eight halves or four floats
        const size_t rowBytes = size_t(m_Padded[0]) * RecordBytes, sliceBytes = rowBytes * size_t(m_Padded[1]);
        const uintptr_t at = records + index[2] * sliceBytes + index[1] * rowBytes + index[0] * RecordBytes;
        __builtin_prefetch(reinterpret_cast<const void *>(at));
        __builtin_prefetch(reinterpret_cast<const void *>(at + rowBytes));
        __builtin_prefetch(reinterpret_cast<const void *>(at + sliceBytes));
        __builtin_prefetch(reinterpret_cast<const void *>(at + sliceBytes + rowBytes));
      }
    }
    alignas(32) float sample[8];
    bool opaque;
    if constexpr (VShading)
    {
      opaque = this->template InterpolateCell<8, VF16C>(cell, f, sample);
    }
    else
    {
      opaque = this->InterpolateCell<4>(cell, f, sample);
    }
    if (!opaque)
    {
      continue;
    }
    const float alpha = std::min(sample[0] * alphaUnit, 1.0f);
    float a;
    if (whole || length >= step * (1.0 - 1e-12))
    {
      a = unitSteps         ? alpha
          : powerOfTwoSteps ? CorrectOpacityPowerOfTwo(alpha, stepPower)
                            : (alpha >= 1.0f ? 1.0f : -std::expm1(stepExponent * std::log1p(-alpha)));
    }
    else
    {
      a = static_cast<float>(CorrectOpacity(double(alpha), length / m_UnitDistance));
    }
    if constexpr (!VShading)
    {
      if (unitSteps && alpha == sample[0] && (whole || length >= step * (1.0 - 1e-12)))
      {
        // a = alpha: w c = (1 - A) alpha (premultiplied / alpha) colorScale, and the division by
        // alpha cancels (it stays only for the color that completes a stopped ray, and for the
        // other segments, whose a differs from alpha).
        const float k = (1.0f - A) * colorScale;
        C[0] += k * sample[1];
        C[1] += k * sample[2];
        C[2] += k * sample[3];
        A += (1.0f - A) * a;
        if (terminate && A >= threshold)
        {
          const float rest = (1.0f - A) * (colorScale / sample[0]);
          C[0] += rest * sample[1];
          C[1] += rest * sample[2];
          C[2] += rest * sample[3];
          A = 1.0f;
          break;
        }
        continue;
      }
    }
    const float toColor = colorScale / sample[0]; // alpha-weighted color (both in record units) to color
    float rgb[3] = { sample[1] * toColor, sample[2] * toColor, sample[3] * toColor };
    if constexpr (VShading)
    {
      const float n[3] = { sample[4], sample[5], sample[6] };
      const float norm2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
      float shadow = 1.0f;
      if (m_Shadows)
      {
        double p[3];
        for (int c = 0; c < 3; ++c)
        {
          p[c] = q[c] + lo[c]; // the sample's continuous index
        }
        shadow = static_cast<float>(ShadowTransmittance(p));
      }
      // n: the voxels' unit normals (or 0) interpolated, not renormalised; m = |n| <= 1, 1 where
      // they agree. Diffuse is the interpolated Lambert term max(0, n . l), plus full light for
      // the rest, 1 - m: where the corners' normals vanish (homogeneous material) or disagree
      // (noise), the sample is lit as if facing the light, blended smoothly. Renormalising the
      // interpolated gradient instead made the lit term jump with whichever corner had the largest
      // gradient: at one sample per voxel that aliased to 4.97/255 RMSE on the phantom against
      // the 1/16-voxel reference (2.74/255 this way, and 1.29 -> 0.52 at two samples per voxel).
      const float m = std::min(1.0f, std::sqrt(norm2) * (1.0f / HalfScale));
      float diffuse =
        1.0f - m + std::max(0.0f, (n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) * (1.0f / HalfScale));
      float specular = 0.0f;
      if (specularK != 0.0f && norm2 > normThreshold * normThreshold)
      {
        const float inverseNorm = 1.0f / std::sqrt(norm2);
        specular =
          m * std::pow(std::max(0.0f, (n[0] * half[0] + n[1] * half[1] + n[2] * half[2]) * inverseNorm), specularPower);
      }
      const float lit = ambient + diffuseK * diffuse * shadow;
      for (int c = 0; c < 3; ++c)
      {
        rgb[c] = rgb[c] * lit + specularK * specular * shadow;
      }
    }
    const float w = (1.0f - A) * a;
    C[0] += w * rgb[0];
    C[1] += w * rgb[1];
    C[2] += w * rgb[2];
    A += w;
    if (terminate && A >= threshold)
    {
      // Completed with this sample's color: the rest of the ray as if the material went on.
      const float rest = 1.0f - A;
      C[0] += rest * rgb[0];
      C[1] += rest * rgb[1];
      C[2] += rest * rgb[2];
      A = 1.0f;
      break;
    }
  }
  rgba[0] = C[0];
  rgba[1] = C[1];
  rgba[2] = C[2];
  rgba[3] = A;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
template <bool VF16C>
ITK_COLORVOLUME_ALWAYS_INLINE void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::RenderTiles(
  const OutputImageRegionType & region,
  OutputImageType * output) const
{
  constexpr bool integerOutput = std::is_integral<OutputComponentType>::value;
  const double bgAlpha = m_Background[3];
  const bool shading = m_Shading;
  OutputPixelType * buffer = output->GetBufferPointer();
  // Tiles of 8 x 8 rays: neighbouring rays read the same voxel records, so a tile's rays find
  // most of them in cache.
  constexpr IndexValueType Tile = TileSize;
  const IndexValueType x0 = region.GetIndex(0), y0 = region.GetIndex(1);
  const IndexValueType x1 = x0 + IndexValueType(region.GetSize(0)), y1 = y0 + IndexValueType(region.GetSize(1));
  for (IndexValueType ty = y0; ty < y1; ty += Tile)
  {
    for (IndexValueType tx = x0; tx < x1; tx += Tile)
    {
      for (IndexValueType y = ty; y < std::min(ty + Tile, y1); ++y)
      {
        for (IndexValueType x = tx; x < std::min(tx + Tile, x1); ++x)
        {
          Index<2> pixel = { { x, y } };
          float rgba[4];
          if (shading)
          {
            this->template RenderPixel<true, VF16C>(pixel, rgba, (x - tx) % m_FetchEvery == 0);
          }
          else
          {
            this->template RenderPixel<false, VF16C>(pixel, rgba, (x - tx) % m_FetchEvery == 0);
          }
          // Over the background: C + (1 - A) b_a b_rgb, alpha A + (1 - A) b_a.
          const double rest = 1.0 - double(rgba[3]);
          const double out[4] = { double(rgba[0]) + rest * bgAlpha * m_Background[0],
                                  double(rgba[1]) + rest * bgAlpha * m_Background[1],
                                  double(rgba[2]) + rest * bgAlpha * m_Background[2],
                                  double(rgba[3]) + rest * bgAlpha };
          OutputPixelType value;
          for (unsigned int c = 0; c < 4; ++c)
          {
            double v = std::isfinite(out[c]) ? out[c] : 0.0;
            if constexpr (integerOutput)
            {
              v = std::min(std::max(v, 0.0), 1.0);
              value[c] = static_cast<OutputComponentType>(
                std::lround(v * double(std::numeric_limits<OutputComponentType>::max())));
            }
            else
            {
              value[c] = static_cast<OutputComponentType>(v);
            }
          }
          buffer[output->ComputeOffset(pixel)] = value;
        }
      }
    }
  }
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::GenerateData()
{
  // Progress: 0 here, then what the bands done on this (the updating) thread add (ITK invokes
  // ProgressEvent only from it), 1 in AfterThreadedGenerateData.
  this->UpdateProgress(0.0f);
  this->AllocateOutputs();
  this->BeforeThreadedGenerateData();
  const OutputImageRegionType region = this->GetOutput()->GetRequestedRegion();
  const SizeValueType bands = (region.GetSize(1) + TileSize - 1) / TileSize;
  const SizeValueType units = std::max<SizeValueType>(
    1, std::min<SizeValueType>(SizeValueType(std::max(this->GetNumberOfWorkUnits(), 1u)), bands));
  std::atomic<SizeValueType> next{ 0 };
  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(static_cast<ThreadIdType>(units));
  threader->ParallelizeArray(
    0,
    units,
    [&](SizeValueType) {
      for (SizeValueType band = next++; band < bands; band = next++)
      {
        OutputImageRegionType part = region;
        part.SetIndex(1, region.GetIndex(1) + IndexValueType(band * TileSize));
        part.SetSize(1, std::min<SizeValueType>(TileSize, region.GetSize(1) - band * TileSize));
        this->DynamicThreadedGenerateData(part);
      }
    },
    nullptr);
  this->AfterThreadedGenerateData();
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::DynamicThreadedGenerateData(
  const OutputImageRegionType & outputRegionForThread)
{
  OutputImageType * output = this->GetOutput();
  TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());
  ColorVolumeMath::DispatchWithVectorKernel<RenderKernel<false>, RenderKernel<true>>(
    this, &outputRegionForThread, output);
  progress.Completed(outputRegionForThread.GetNumberOfPixels());
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
bool
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::TransformPhysicalPointToImage(
  const PointType & point,
  ContinuousIndex<double, 2> & pixel) const
{
  using namespace RayCastDetail;
  const double rel[3] = { point[0] - m_Eye[0], point[1] - m_Eye[1], point[2] - m_Eye[2] };
  const double depth = Dot(rel, m_Forward);
  double x = Dot(rel, m_Right), y = Dot(rel, m_Up);
  if (m_Projection == ProjectionEnum::Perspective)
  {
    if (!(depth > 0.0))
    {
      return false;
    }
    x /= depth;
    y /= depth;
  }
  pixel[0] = x / m_PixelSize + 0.5 * (double(m_OutputSize[0]) - 1.0);
  pixel[1] = 0.5 * (double(m_OutputSize[1]) - 1.0) - y / m_PixelSize;
  return depth > 0.0 || m_Projection == ProjectionEnum::Orthographic;
}

template <typename TColorImage, typename TOpacityImage, typename TOutputImage>
void
ColorVolumeRayCastImageFilter<TColorImage, TOpacityImage, TOutputImage>::PrintSelf(std::ostream & os,
                                                                                   Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "ViewDirection: " << m_ViewDirection << std::endl;
  os << indent << "ViewUp: " << m_ViewUp << std::endl;
  os << indent << "Projection: " << m_Projection << std::endl;
  os << indent << "FocalPoint: " << m_FocalPoint << (m_UseFocalPoint ? "" : " (unused: centre of the box)")
     << std::endl;
  os << indent << "CameraDistance: " << m_CameraDistance << std::endl;
  os << indent << "ViewAngle: " << m_ViewAngle << std::endl;
  os << indent << "Zoom: " << m_Zoom << std::endl;
  os << indent << "OutputSize: " << m_OutputSize << std::endl;
  os << indent << "SampleDistance: " << m_SampleDistance << std::endl;
  os << indent << "OpacityUnitDistance: " << m_OpacityUnitDistance << std::endl;
  os << indent << "EarlyRayTerminationThreshold: " << m_EarlyRayTerminationThreshold << std::endl;
  os << indent << "EmptySpaceSkipping: " << (m_EmptySpaceSkipping ? "On" : "Off") << std::endl;
  os << indent << "Background: " << m_Background << std::endl;
  os << indent << "Shading: " << (m_Shading ? "On" : "Off") << std::endl;
  os << indent << "Shadows: " << (m_Shadows ? "On" : "Off") << std::endl;
  os << indent << "AmbientCoefficient: " << m_AmbientCoefficient << std::endl;
  os << indent << "DiffuseCoefficient: " << m_DiffuseCoefficient << std::endl;
  os << indent << "SpecularCoefficient: " << m_SpecularCoefficient << std::endl;
  os << indent << "SpecularPower: " << m_SpecularPower << std::endl;
  os << indent << "Headlight: " << (m_Headlight ? "On" : "Off") << std::endl;
  os << indent << "LightDirection: " << m_LightDirection << std::endl;
  os << indent << "CropRegion: " << (m_UseCropRegion ? "" : "(unused) ") << m_CropRegion << std::endl;
  os << indent << "CropBox: " << (m_UseCropBox ? "" : "(unused) ") << m_CropBoxCorners[0] << " - "
     << m_CropBoxCorners[1] << std::endl;
  os << indent << "ClipPlanes: " << m_ClipPlanes.size() << std::endl;
  for (const auto & plane : m_ClipPlanes)
  {
    os << indent.GetNextIndent() << "point " << plane.point << " normal " << plane.normal << std::endl;
  }
}

} // end namespace itk

#endif
