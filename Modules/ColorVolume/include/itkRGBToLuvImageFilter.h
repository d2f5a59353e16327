/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRGBToLuvImageFilter_h
#define itkRGBToLuvImageFilter_h

#include "itkImageToImageFilter.h"
#include "itkColorProfile.h"
#include "itkColorVolumeMath.h"
#include "itkPixelTraits.h"

#include <memory>
#include <type_traits>
#include <vector>

namespace itk
{
namespace Functor
{
/** \class RGBToLuv
 * \brief Converts RGB pixels to CIE L*u*v* (CIE 1976), for one pixel or a contiguous run.
 *
 * Holds a ColorProfile and what is precomputed from it: the transfer-curve table for 8- and
 * 16-bit input, and the four rows that map linear RGB straight to
 * t = Y/Yn, d = X + 15Y + 3Z, nu = 4X - u'n d and nv = 9Y - v'n d. Then
 *
 *   L* = 116 cbrt(t) - 16 if t > epsilon, else kappa t   (epsilon = 216/24389, kappa = 24389/27)
 *   u* = 13 L* (u' - u'n) = 13 L* nu / d,   v* = 13 L* nv / d
 *
 * Writing u' - u'n as nu/d (one dot product) avoids the cancellation of 4X/d - u'n, so white
 * maps to u* = v* = 0 to rounding. Computation is in the output's component type (float or
 * double); the cube root is ColorVolumeMath::FastCbrt (measured against std::cbrt in
 * Testing/Benchmarks).
 *
 * Numerical policy:
 * - Integer input is normalised by its type's maximum (255, 65535) through a table.
 * - Float input is used as given, without clamping: below 0 the transfer curve's linear segment
 *   is extended (ColorProfileEnums::Transfer). Only magnitudes beyond +-2^20, far outside any
 *   image and where intermediate results would overflow, saturate at +-2^20; NaN components are
 *   read as 0.
 * - d = X + 15Y + 3Z = 0 (black) gives u* = v* = 0, and black gives (0, 0, 0).
 * - For out-of-gamut input whose d nearly cancels, u' - u'n and v' - v'n saturate at +-1e4.
 * - Hence no NaN or Inf for any input.
 *
 * \ingroup ColorVolume
 */
template <typename TInput, typename TOutput>
class RGBToLuv
{
public:
  using InputComponentType = typename PixelTraits<TInput>::ValueType;
  using OutputComponentType = typename PixelTraits<TOutput>::ValueType;
  using RealType = OutputComponentType;

  static_assert(PixelTraits<TInput>::Dimension == 3, "RGBToLuv needs a 3-component input pixel");
  static_assert(PixelTraits<TOutput>::Dimension == 3, "RGBToLuv needs a 3-component output pixel");
  static_assert(std::is_floating_point<OutputComponentType>::value, "RGBToLuv output components are float or double");
  static_assert(sizeof(TOutput) == 3 * sizeof(OutputComponentType), "output pixel must be 3 packed components");
  static_assert(std::is_floating_point<InputComponentType>::value ||
                  (std::is_integral<InputComponentType>::value && std::is_unsigned<InputComponentType>::value &&
                   sizeof(InputComponentType) <= 2),
                "RGBToLuv input components are unsigned char, unsigned short, float or double");

  static constexpr bool InputIsInteger = std::is_integral<InputComponentType>::value;
  /** Magnitude at which float input saturates. */
  static constexpr double InputSaturation = 1048576.0;
  /** Magnitude at which u' - u'n and v' - v'n saturate. */
  static constexpr double ChromaticitySaturation = 1.0e4;

  RGBToLuv() { this->SetProfile(ColorProfile::SRGB()); }

  /** Sets the profile and rebuilds the precomputed rows and tables. */
  void
  SetProfile(const ColorProfile & profile)
  {
    m_Profile = profile;
    const ColorProfile::MatrixType & m = profile.GetRGBToXYZMatrix();
    const double yn = profile.GetWhiteXYZ()[1];
    const double un = profile.GetWhiteUPrime();
    const double vn = profile.GetWhiteVPrime();
    for (unsigned int c = 0; c < 3; ++c)
    {
      const double dc = m(0, c) + 15.0 * m(1, c) + 3.0 * m(2, c);
      m_T[c] = static_cast<RealType>(m(1, c) / yn);
      m_D[c] = static_cast<RealType>(dc);
      m_NU[c] = static_cast<RealType>(4.0 * m(0, c) - un * dc);
      m_NV[c] = static_cast<RealType>(9.0 * m(1, c) - vn * dc);
    }
    if constexpr (InputIsInteger)
    {
      constexpr size_t maxValue = std::numeric_limits<InputComponentType>::max();
      auto table = std::make_shared<std::vector<RealType>>(maxValue + 1);
      for (size_t i = 0; i <= maxValue; ++i)
      {
        (*table)[i] = static_cast<RealType>(profile.ToLinear(static_cast<double>(i) / static_cast<double>(maxValue)));
      }
      m_Table = table;
    }
  }

  const ColorProfile &
  GetProfile() const
  {
    return m_Profile;
  }

  bool
  operator==(const RGBToLuv & other) const
  {
    return m_Profile == other.m_Profile;
  }
  bool
  operator!=(const RGBToLuv & other) const
  {
    return !(*this == other);
  }

  /** Linear light of one encoded component (table for integer input). */
  ITK_COLORVOLUME_ALWAYS_INLINE RealType
  Linearize(InputComponentType c) const
  {
    if constexpr (InputIsInteger)
    {
      return (*m_Table)[c];
    }
    else
    {
      double v = static_cast<double>(c);
      v = (v == v) ? v : 0.0; // NaN reads as 0
      v = std::min(std::max(v, -InputSaturation), InputSaturation);
      return static_cast<RealType>(m_Profile.ToLinear(v));
    }
  }

  /** One pixel. */
  inline TOutput
  operator()(const TInput & in) const
  {
    RealType r[1] = { Linearize(in[0]) };
    RealType g[1] = { Linearize(in[1]) };
    RealType b[1] = { Linearize(in[2]) };
    RealType L[1], u[1], v[1];
    LinearToLuv(r, g, b, L, u, v, 1);
    TOutput out;
    out[0] = L[0];
    out[1] = u[0];
    out[2] = v[0];
    return out;
  }

  /** A contiguous run of \a n pixels, compiled for the CPU's best instruction set
   * (ColorVolumeMath::GetInstructionSet: the baseline, AVX2 + FMA or AVX-512). */
  void
  Convert(const TInput * in, TOutput * out, size_t n) const
  {
    ColorVolumeMath::Dispatch<ConvertKernel>(this, in, out, n);
  }

  /** ConvertBlocks for ColorVolumeMath::Dispatch. */
  struct ConvertKernel
  {
    static ITK_COLORVOLUME_ALWAYS_INLINE void
    Run(const RGBToLuv * self, const TInput * in, TOutput * out, size_t n)
    {
      self->ConvertBlocks(in, out, n);
    }
  };

  /** The kernel, in blocks: the transfer curve into three planar arrays (a table gather for
   * integer input), the conversion as a plain planar loop that vectorises on every level (on the
   * SSE2 baseline too; there interleaved stores of 3 would need SSSE3 shuffles), then the
   * interleaving into the output pixels. */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  ConvertBlocks(const TInput * in, TOutput * out, size_t n) const
  {
    constexpr size_t Block = 256;
    alignas(64) RealType r[Block];
    alignas(64) RealType g[Block];
    alignas(64) RealType b[Block];
    alignas(64) RealType L[Block];
    alignas(64) RealType u[Block];
    alignas(64) RealType v[Block];
    RealType * o = reinterpret_cast<RealType *>(out);
    for (size_t start = 0; start < n; start += Block)
    {
      const size_t m = std::min(Block, n - start);
      const TInput * p = in + start;
      if constexpr (InputIsInteger)
      {
        const RealType * table = m_Table->data();
        for (size_t i = 0; i < m; ++i)
        {
          r[i] = table[p[i][0]];
          g[i] = table[p[i][1]];
          b[i] = table[p[i][2]];
        }
      }
      else
      {
        for (size_t i = 0; i < m; ++i)
        {
          r[i] = Linearize(p[i][0]);
          g[i] = Linearize(p[i][1]);
          b[i] = Linearize(p[i][2]);
        }
      }
      LinearToLuv(r, g, b, L, u, v, m);
      RealType * q = o + 3 * start;
      for (size_t i = 0; i < m; ++i)
      {
        q[3 * i] = L[i];
        q[3 * i + 1] = u[i];
        q[3 * i + 2] = v[i];
      }
    }
  }

  /** Linear RGB -> L*u*v*, planar in and out. */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  LinearToLuv(const RealType * __restrict r,
              const RealType * __restrict g,
              const RealType * __restrict b,
              RealType * __restrict Lout,
              RealType * __restrict uout,
              RealType * __restrict vout,
              size_t n) const
  {
    constexpr RealType eps = static_cast<RealType>(ColorVolumeMath::CIEEpsilon);
    constexpr RealType kappa = static_cast<RealType>(ColorVolumeMath::CIEKappa);
    constexpr RealType qmax = static_cast<RealType>(ChromaticitySaturation);
    const RealType t0 = m_T[0], t1 = m_T[1], t2 = m_T[2];
    const RealType d0 = m_D[0], d1 = m_D[1], d2 = m_D[2];
    const RealType u0 = m_NU[0], u1 = m_NU[1], u2 = m_NU[2];
    const RealType v0 = m_NV[0], v1 = m_NV[1], v2 = m_NV[2];
    for (size_t i = 0; i < n; ++i)
    {
      const RealType R = r[i], G = g[i], B = b[i];
      const RealType t = t0 * R + t1 * G + t2 * B;
      const RealType d = d0 * R + d1 * G + d2 * B;
      const RealType nu = u0 * R + u1 * G + u2 * B;
      const RealType nv = v0 * R + v1 * G + v2 * B;
      // Plain selects on computed values. GCC if-converts (and so vectorises) this loop only
      // with -fno-trapping-math, which the ColorVolume target adds: IEEE results are unchanged.
      const RealType c = ColorVolumeMath::FastCbrt(t > eps ? t : eps);
      const RealType L = t > eps ? RealType(116) * c - RealType(16) : kappa * t;
      // Two divisions rather than a reciprocal: 1/d overflows for denormal d, nu/d does not.
      const bool zero = d == RealType(0);
      const RealType divisor = zero ? RealType(1) : d;
      RealType qu = zero ? RealType(0) : nu / divisor;
      RealType qv = zero ? RealType(0) : nv / divisor;
      qu = qu < -qmax ? -qmax : (qu > qmax ? qmax : qu);
      qv = qv < -qmax ? -qmax : (qv > qmax ? qmax : qv);
      Lout[i] = L;
      uout[i] = RealType(13) * L * qu;
      vout[i] = RealType(13) * L * qv;
    }
  }

private:
  ColorProfile m_Profile;
  RealType m_T[3]{};
  RealType m_D[3]{};
  RealType m_NU[3]{};
  RealType m_NV[3]{};
  std::shared_ptr<const std::vector<RealType>> m_Table;
};
} // end namespace Functor

/** \class RGBToLuvImageFilter
 * \brief Converts an RGB image to CIE L*u*v* (Ebert et al. 2002, section 4.1).
 *
 * Input pixels: RGBPixel<T> or Vector<T, 3> for T in {unsigned char, unsigned short, float,
 * double}; output pixels: Vector<float, 3> or Vector<double, 3> holding (L*, u*, v*), any image
 * dimension. The color space is a ColorProfile: sRGB/D65 by default, the paper's NTSC 1953 /
 * Illuminant C with gamma 2.2 or linear input, or any user primaries or matrix (see
 * ColorProfile for every constant). The numerical policy is Functor::RGBToLuv's: exact CIE
 * constants, black -> (0, 0, 0), no NaN or Inf for any input, float input not clamped.
 *
 * Each thread converts whole scanlines with Functor::RGBToLuv::Convert (table linearisation for
 * 8/16-bit input, then a vectorisable loop), so the output is bit-identical for any number of
 * threads and stream divisions.
 *
 * \sa LuvToRGBImageFilter, ColorProfile
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage>
class ITK_TEMPLATE_EXPORT RGBToLuvImageFilter : public ImageToImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RGBToLuvImageFilter);

  using Self = RGBToLuvImageFilter;
  using Superclass = ImageToImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(RGBToLuvImageFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using InputPixelType = typename InputImageType::PixelType;
  using OutputPixelType = typename OutputImageType::PixelType;
  using OutputImageRegionType = typename OutputImageType::RegionType;
  using FunctorType = Functor::RGBToLuv<InputPixelType, OutputPixelType>;

  static constexpr unsigned int ImageDimension = TOutputImage::ImageDimension;
  static_assert(TInputImage::ImageDimension == TOutputImage::ImageDimension, "input and output dimensions differ");

  /** The RGB color space (default ColorProfile::SRGB()). */
  itkSetMacro(Profile, ColorProfile);
  itkGetConstReferenceMacro(Profile, ColorProfile);

  void
  SetProfileToSRGB()
  {
    this->SetProfile(ColorProfile::SRGB());
  }
  void
  SetProfileToNTSC1953(double gamma = 2.2)
  {
    this->SetProfile(ColorProfile::NTSC1953(gamma));
  }
  void
  SetProfileToNTSC1953Linear()
  {
    this->SetProfile(ColorProfile::NTSC1953Linear());
  }

  /** The functor as used by the last Update() (its tables built from the profile). */
  const FunctorType &
  GetFunctor() const
  {
    return m_Functor;
  }

protected:
  RGBToLuvImageFilter();
  ~RGBToLuvImageFilter() override = default;

  /** An empty input is an error at Update(), not an empty image. */
  void
  GenerateInputRequestedRegion() override
  {
    Superclass::GenerateInputRequestedRegion();
    ColorVolumeDetail::VerifyInputNotEmpty(this);
  }

  void
  VerifyPreconditions() ITKv5_CONST override;

  void
  BeforeThreadedGenerateData() override;

  void
  DynamicThreadedGenerateData(const OutputImageRegionType & outputRegionForThread) override;

  /** Reports progress 1 from the calling thread (worker threads' reports may not reach observers). */
  void
  AfterThreadedGenerateData() override
  {
    this->UpdateProgress(1.0f);
  }

  /** Reuses the previous update's output buffer when nobody else holds it
   * (ColorVolumeDetail::OutputBufferRecycler: no page faults on re-execution or the next piece). */
  void
  AllocateOutputs() override
  {
    m_OutputRecycler.Allocate(this->GetOutput());
  }

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  ColorProfile m_Profile{ ColorProfile::SRGB() };
  FunctorType m_Functor;
  ColorVolumeDetail::OutputBufferRecycler<TOutputImage> m_OutputRecycler;
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkRGBToLuvImageFilter.hxx"
#endif

#endif
