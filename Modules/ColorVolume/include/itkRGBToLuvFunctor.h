/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRGBToLuvFunctor_h
#define itkRGBToLuvFunctor_h

#include "itkColorProfile.h"
#include "itkColorVolumeDispatch.h"
#include "itkColorVolumeFastMath.h"
#include "itkRGBToLuvFloatCurve.h"
#include "itkPixelTraits.h"
#include "itkRGBToLuvAVX512Kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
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
 * double); the cube root is ColorVolumeMath::FastCbrt (under one ulp); the multiply-adds are fused (std::fma) on every
 * level. For integer input under a profile that keeps d > 0 for every color but black (IsBounded(): every built-in
 * profile) u* and v* are 13 nu (L* / d) and 13 nv (L* / d), without the saturation below, which
 * cannot act there, and for 8-bit input and float output on AVX-512 the cube root is
 * ColorVolumeMath::FastCbrtUnit (a table's first guess: one permute in the kernels, a slow
 * gather in compiled loops). 8-bit input with float output has hand-vectorised AVX-512 kernels
 * (ConvertEightBitAVX512, ConvertEightBitVBMI) for such profiles, with the same operations in the
 * same order as the portable loop on that level, hence the same bits. So every level gives the
 * same bits, except that this bounded float path on AVX-512 differs from the lower levels by its
 * cube root (both under one ulp from the exact one; every level's accuracy is tested).
 *
 * Numerical policy:
 * - Integer input is normalised by its type's maximum (255, 65535) through a table.
 * - Float input with float output takes the sRGB or gamma curve's power from a
 *   ColorVolumeMath::PowerCurveTable (within one ulp, in float lanes) where the table covers the
 *   value (magnitudes from 2^-5 to 8, gamma up to 4.5), else ColorVolumeMath::FastPow (half an
 *   ulp, in double lanes); double output always takes FastPow.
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
      m_NU[c] = static_cast<RealType>(13.0 * (4.0 * m(0, c) - un * dc));
      m_NV[c] = static_cast<RealType>(13.0 * (9.0 * m(1, c) - vn * dc));
    }
    m_Bounded = false;
    m_PowerCurve.reset();
    if constexpr (HasFloatCurveTable)
    {
      const bool srgb = profile.GetTransfer() == ColorProfileEnums::Transfer::SRGB;
      if (srgb || profile.GetTransfer() == ColorProfileEnums::Transfer::Gamma)
      {
        auto curve =
          std::make_shared<ColorVolumeMath::PowerCurveTable>(srgb ? 2.4 : profile.GetGamma(), srgb ? 0.055 : 0.0);
        if (curve->IsAccurate())
        {
          m_PowerCurve = curve;
        }
      }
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
      // Bounded (see LinearToLuv): the table's values are finite and >= 0, every d row is > 0
      // and |13 nu|, |13 nv| rows are at most 13 * 1000 d rows. Then d = 0 only for black and
      // |u' - u'n|, |v' - v'n| <= 1000 < ChromaticitySaturation for every integer input.
      bool bounded = true;
      RealType tableMax = 0;
      for (RealType value : *table)
      {
        bounded = bounded && std::isfinite(value) && value >= RealType(0);
        tableMax = std::max(tableMax, value);
      }
      // And t below 2 for every color (ColorVolumeMath::FastCbrtUnit's range; white gives 1).
      RealType tMax = 0;
      for (unsigned int c = 0; c < 3; ++c)
      {
        tMax += std::max(m_T[c], RealType(0)) * tableMax;
      }
      bounded = bounded && tMax <= RealType(1.99);
      for (unsigned int c = 0; c < 3; ++c)
      {
        const RealType limit = RealType(13000) * m_D[c];
        bounded = bounded && m_D[c] > RealType(0) && std::isfinite(limit) && std::abs(m_NU[c]) <= limit &&
                  std::abs(m_NV[c]) <= limit;
      }
      m_Bounded = bounded;
      if constexpr (HasEightBitAVX512Kernel)
      {
        // For the AVX-512 kernels: the table's floats split into halves and bytes.
        auto halves = std::make_shared<RGBToLuvKernels::EightBitTable>();
        for (size_t i = 0; i < 256; ++i)
        {
          uint32_t bits;
          std::memcpy(&bits, table->data() + i, sizeof(bits));
          halves->high[i] = static_cast<uint16_t>(bits >> 16);
          halves->low[i] = static_cast<uint16_t>(bits & 0xffffu);
          for (unsigned int k = 0; k < 4; ++k)
          {
            halves->planes[k][i] = static_cast<uint8_t>(bits >> (8 * k));
          }
        }
        m_TableHalves = halves;
      }
    }
  }

  const ColorProfile &
  GetProfile() const
  {
    return m_Profile;
  }

  /** Whether Convert's AVX-512 kernels write with streaming stores, which write whole 64-byte
   * lines without reading them from memory first (one line in 16 still with normal stores, see
   * ConvertEightBitVBMI): for an output larger than the caches. RGBToLuvImageFilter sets it for
   * each update (ColorVolumeDetail::StreamingStoreBytes); a small output is better stored
   * normally, to stay in the cache for the next filter. The values are the same either way.
   * Default off. */
  void
  SetStreamingStores(bool streaming)
  {
    m_StreamingStores = streaming;
  }
  bool
  GetStreamingStores() const
  {
    return m_StreamingStores;
  }

  /** Whether the profile and input type allow the bounded formulas (see LinearToLuv) and so the
   * AVX-512 kernels: 8/16-bit input and a profile whose rows keep d > 0 for every color but black
   * (every built-in profile). Other profiles take the general path, with saturation. */
  bool
  IsBounded() const
  {
    return m_Bounded;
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
      if constexpr (HasFloatCurveTable)
      {
        if (m_PowerCurve)
        {
          return this->LinearizeCurveOne(c);
        }
      }
      const double v = static_cast<double>(c);
      switch (m_Profile.GetTransfer())
      {
        case ColorProfileEnums::Transfer::SRGB:
          return static_cast<RealType>(LinearizeFloat<ColorProfileEnums::Transfer::SRGB>(v, 0.0));
        case ColorProfileEnums::Transfer::Gamma:
          return static_cast<RealType>(LinearizeFloat<ColorProfileEnums::Transfer::Gamma>(v, m_Profile.GetGamma()));
        default:
          return static_cast<RealType>(LinearizeFloat<ColorProfileEnums::Transfer::Linear>(v, 0.0));
      }
    }
  }

  /** Linear light of an encoded float component \a v: ColorProfile::ToLinear's curve (\a VTransfer,
   * with \a gamma for a gamma curve), its powers by ColorVolumeMath::FastPow (relative error below
   * 1e-13, so the float result is ToLinear's but for values within 1e-13 of a tie between two
   * floats), branch-free so that a line of them vectorises. NaN reads as 0; values clamp to
   * +-InputSaturation. */
  template <ColorProfileEnums::Transfer VTransfer>
  static ITK_COLORVOLUME_ALWAYS_INLINE double
  LinearizeFloat(double v, double gamma)
  {
    v = (v == v) ? v : 0.0;
    v = std::min(std::max(v, -InputSaturation), InputSaturation);
    if constexpr (VTransfer == ColorProfileEnums::Transfer::SRGB)
    {
      const bool power = v > 0.04045;
      const double p = ColorVolumeMath::FastPow(power ? (v + 0.055) / 1.055 : 1.0, 2.4);
      return power ? p : v / 12.92;
    }
    else if constexpr (VTransfer == ColorProfileEnums::Transfer::Gamma)
    {
      const double a = std::fabs(v);
      const double p = ColorVolumeMath::FastPow(a > 0.0 ? a : 1.0, gamma);
      return a > 0.0 ? (v > 0.0 ? p : -p) : 0.0;
    }
    else
    {
      return v;
    }
  }

  /** Whether float input to float output linearizes through a ColorVolumeMath::PowerCurveTable
   * (for the sRGB and gamma curves whose table IsAccurate). */
  static constexpr bool HasFloatCurveTable =
    std::is_same<InputComponentType, float>::value && std::is_same<RealType, float>::value;

  /** LinearizeFloat for float input and output, by the profile's curve table where it covers
   * the value (RGBToLuvKernels::LinearizeCurveLine: within one ulp), else by LinearizeFloat. */
  template <ColorProfileEnums::Transfer VTransfer>
  ITK_COLORVOLUME_ALWAYS_INLINE void
  LinearizeCurveLine(const float * __restrict in, float * __restrict out, size_t count) const
  {
    const ColorVolumeMath::PowerCurveTable & curve = *m_PowerCurve;
    RGBToLuvKernels::LinearizeCurveLine<VTransfer == ColorProfileEnums::Transfer::SRGB>(
      curve, in, out, count, static_cast<float>(InputSaturation), [&curve](float v) {
        return static_cast<float>(LinearizeFloat<VTransfer>(static_cast<double>(v), curve.GetGamma()));
      });
  }

  /** LinearizeCurveLine for a block of \a m pixels into planar \a r, \a g, \a b, if the input,
   * output and profile have a curve table (else false, and nothing is written). */
  ITK_COLORVOLUME_ALWAYS_INLINE bool
  LinearizeCurveBlock(const TInput * __restrict p,
                      RealType * __restrict r,
                      RealType * __restrict g,
                      RealType * __restrict b,
                      size_t m) const
  {
    if constexpr (HasFloatCurveTable)
    {
      static_assert(sizeof(TInput) == 3 * sizeof(float), "float input pixels must be 3 packed components");
      if (!m_PowerCurve)
      {
        return false;
      }
      constexpr size_t Block = 256;
      alignas(64) float linear[3 * Block];
      const auto * flat = reinterpret_cast<const float *>(p);
      for (size_t start = 0; start < m; start += Block)
      {
        const size_t k = std::min(Block, m - start);
        if (m_Profile.GetTransfer() == ColorProfileEnums::Transfer::SRGB)
        {
          LinearizeCurveLine<ColorProfileEnums::Transfer::SRGB>(flat + 3 * start, linear, 3 * k);
        }
        else
        {
          LinearizeCurveLine<ColorProfileEnums::Transfer::Gamma>(flat + 3 * start, linear, 3 * k);
        }
        for (size_t i = 0; i < k; ++i)
        {
          r[start + i] = linear[3 * i];
          g[start + i] = linear[3 * i + 1];
          b[start + i] = linear[3 * i + 2];
        }
      }
      return true;
    }
    else
    {
      (void)p, (void)r, (void)g, (void)b, (void)m;
      return false;
    }
  }

  /** LinearizeCurveLine of one component. */
  ITK_COLORVOLUME_ALWAYS_INLINE float
  LinearizeCurveOne(float c) const
  {
    float linear;
    if (m_Profile.GetTransfer() == ColorProfileEnums::Transfer::SRGB)
    {
      LinearizeCurveLine<ColorProfileEnums::Transfer::SRGB>(&c, &linear, 1);
    }
    else
    {
      LinearizeCurveLine<ColorProfileEnums::Transfer::Gamma>(&c, &linear, 1);
    }
    return linear;
  }

  /** Linearize for a run of \a n float pixels into planar \a r, \a g, \a b. */
  template <ColorProfileEnums::Transfer VTransfer>
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  LinearizeLine(const TInput * __restrict p,
                RealType * __restrict r,
                RealType * __restrict g,
                RealType * __restrict b,
                size_t n,
                double gamma)
  {
    for (size_t i = 0; i < n; ++i)
    {
      r[i] = static_cast<RealType>(LinearizeFloat<VTransfer>(static_cast<double>(p[i][0]), gamma));
      g[i] = static_cast<RealType>(LinearizeFloat<VTransfer>(static_cast<double>(p[i][1]), gamma));
      b[i] = static_cast<RealType>(LinearizeFloat<VTransfer>(static_cast<double>(p[i][2]), gamma));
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
    this->LinearToLuvOf(r, g, b, L, u, v, 1);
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
#if ITK_COLORVOLUME_DISPATCH
    if constexpr (HasEightBitAVX512Kernel || HasFloatCurveTable)
    {
      const bool kernel = HasEightBitAVX512Kernel ? m_Bounded : m_PowerCurve != nullptr;
      if (kernel && n >= 32 && ColorVolumeMath::GetInstructionSet() == ColorVolumeMath::InstructionSet::AVX512)
      {
        bool stream = false;
        if (m_StreamingStores && n >= 256)
        {
          // The kernels stream whole 64-byte lines (16 pixels are 3 lines): the first pixels, up
          // to 15, go to the portable loop so that the kernel starts at a line (a float's address
          // is a multiple of 4, and 12 k mod 64 takes every such value for k < 16).
          size_t head = 0;
          while (head < 16 && (reinterpret_cast<uintptr_t>(out + head) & 63) != 0)
          {
            ++head;
          }
          stream = head < 16;
          if (stream && head > 0)
          {
            ColorVolumeMath::Dispatch<ConvertKernel>(this, in, out, head);
            in += head;
            out += head;
            n -= head;
          }
        }
        const size_t done = stream ? this->ConvertAVX512<true>(in, out, n) : this->ConvertAVX512<false>(in, out, n);
        in += done;
        out += done;
        n -= done;
      }
    }
#endif
    if (n > 0)
    {
      if constexpr (InputIsInteger)
      {
        ColorVolumeMath::Dispatch<ConvertKernel>(this, in, out, n);
      }
      else
      {
        ColorVolumeMath::DispatchWide<ConvertKernel>(this, in, out, n); // FastPow's arithmetic bounds it
      }
    }
  }

  /** Whether Convert has a hand-vectorised AVX-512 kernel for this pixel pair (8-bit in, float out). */
  static constexpr bool HasEightBitAVX512Kernel =
    std::is_same<InputComponentType, unsigned char>::value && std::is_same<RealType, float>::value;

#if ITK_COLORVOLUME_DISPATCH
  /** Convert's AVX-512 kernel for this pixel pair (8-bit input under a bounded profile, or float
   * input with a curve table): returns how many of the \a n pixels it converted. */
  template <bool VStream>
  size_t
  ConvertAVX512(const TInput * in, TOutput * out, size_t n) const
  {
    const RGBToLuvKernels::LuvRows rows{ m_T, m_D, m_NU, m_NV };
    auto * dst = reinterpret_cast<float *>(out);
    if constexpr (HasEightBitAVX512Kernel)
    {
      const auto * src = reinterpret_cast<const unsigned char *>(in);
      const RGBToLuvKernels::EightBitTable & table = *m_TableHalves;
      return ColorVolumeMath::UseAVX512VBMI()
               ? RGBToLuvKernels::ConvertEightBitVBMI<VStream>(rows, table, src, dst, n)
               : RGBToLuvKernels::ConvertEightBitAVX512<VStream>(rows, table, src, dst, n);
    }
    else
    {
      const auto * src = reinterpret_cast<const float *>(in);
      constexpr auto qmax = static_cast<float>(13.0 * ChromaticitySaturation);
      const auto srgb = [this](const float * p, float * q, size_t count) {
        this->LinearizeCurveLine<ColorProfileEnums::Transfer::SRGB>(p, q, count);
      };
      const auto gamma = [this](const float * p, float * q, size_t count) {
        this->LinearizeCurveLine<ColorProfileEnums::Transfer::Gamma>(p, q, count);
      };
      if (m_Profile.GetTransfer() == ColorProfileEnums::Transfer::SRGB)
      {
        return RGBToLuvKernels::ConvertFloatAVX512<VStream>(rows, qmax, srgb, src, dst, n);
      }
      return RGBToLuvKernels::ConvertFloatAVX512<VStream>(rows, qmax, gamma, src, dst, n);
    }
  }
#endif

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
      else if (!this->LinearizeCurveBlock(p, r, g, b, m))
      {
        switch (m_Profile.GetTransfer())
        {
          case ColorProfileEnums::Transfer::SRGB:
            LinearizeLine<ColorProfileEnums::Transfer::SRGB>(p, r, g, b, m, 0.0);
            break;
          case ColorProfileEnums::Transfer::Gamma:
            LinearizeLine<ColorProfileEnums::Transfer::Gamma>(p, r, g, b, m, m_Profile.GetGamma());
            break;
          default:
            LinearizeLine<ColorProfileEnums::Transfer::Linear>(p, r, g, b, m, 0.0);
            break;
        }
      }
      this->LinearToLuvOf(r, g, b, L, u, v, m);
      RealType * q = o + 3 * start;
      for (size_t i = 0; i < m; ++i)
      {
        q[3 * i] = L[i];
        q[3 * i + 1] = u[i];
        q[3 * i + 2] = v[i];
      }
    }
  }

  /** LinearToLuv with this functor's path: bounded or not, and where the AVX-512 kernels run (8-bit
   * input, float output, the AVX-512 level) FastCbrtUnit, as in the kernels (whose table lookups
   * are one permute each). Elsewhere FastCbrt, as the compiler's gathers for the table are
   * slower than its arithmetic there, but for float input and output, which takes FastCbrtUnit
   * below 2 on every level (see LinearToLuv). The level is the one Dispatch runs
   * (GetInstructionSet), so a run's kernel, head and tail agree. */
  ITK_COLORVOLUME_ALWAYS_INLINE void
  LinearToLuvOf(const RealType * r,
                const RealType * g,
                const RealType * b,
                RealType * L,
                RealType * u,
                RealType * v,
                size_t n) const
  {
    if (!m_Bounded)
    {
      LinearToLuv<false, false>(r, g, b, L, u, v, n);
    }
    else if (HasEightBitAVX512Kernel && ColorVolumeMath::GetInstructionSet() == ColorVolumeMath::InstructionSet::AVX512)
    {
      LinearToLuv<true, true>(r, g, b, L, u, v, n);
    }
    else
    {
      LinearToLuv<true, false>(r, g, b, L, u, v, n);
    }
  }

  /** Linear RGB -> L*u*v*, planar in and out. The rows give t, d and 13 nu, 13 nv (13 folded
   * into the rows). \a Bounded (m_Bounded: integer input through a table of values >= 0 and a
   * profile whose d rows are positive and whose chromaticity rows are at most 1000 times them):
   * then d = 0 only for black, u' - u'n and v' - v'n never come near ChromaticitySaturation, and
   * u* = 13 nu (L* / d), v* = 13 nv (L* / d), one division and two multiplies; and t < 2, so
   * that with \a UnitCbrt a float cube root is ColorVolumeMath::FastCbrtUnit (a table's first
   * guess, one step) instead of FastCbrt. Otherwise the quotients 13 nu / d, 13 nv / d saturate
   * at +-13 ChromaticitySaturation and are multiplied by L*. For float input and output the cube
   * root is FastCbrtUnit where t < 2 (every color up to twice the white's luminance: one
   * permute-pair lookup on AVX-512, where ConvertFloatAVX512 takes FastCbrt only for a vector
   * with a larger t) and FastCbrt beyond, on every level: both are within one ulp. */
  template <bool Bounded, bool UnitCbrt>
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
    constexpr RealType qmax = static_cast<RealType>(13.0 * ChromaticitySaturation);
    const RealType t0 = m_T[0], t1 = m_T[1], t2 = m_T[2];
    const RealType d0 = m_D[0], d1 = m_D[1], d2 = m_D[2];
    const RealType u0 = m_NU[0], u1 = m_NU[1], u2 = m_NU[2];
    const RealType v0 = m_NV[0], v1 = m_NV[1], v2 = m_NV[2];
    for (size_t i = 0; i < n; ++i)
    {
      const RealType R = r[i], G = g[i], B = b[i];
      // Fused multiply-adds (one instruction from AVX2 on, and the same bits on every level).
      const RealType t = std::fma(t2, B, std::fma(t1, G, t0 * R));
      const RealType d = std::fma(d2, B, std::fma(d1, G, d0 * R));
      const RealType nu = std::fma(u2, B, std::fma(u1, G, u0 * R));
      const RealType nv = std::fma(v2, B, std::fma(v1, G, v0 * R));
      // Plain selects on computed values. GCC if-converts (and so vectorises) this loop only
      // with -fno-trapping-math, which the ColorVolume target adds: IEEE results are unchanged.
      const RealType x = t > eps ? t : eps;
      RealType c;
      if constexpr (Bounded && UnitCbrt && std::is_same<RealType, float>::value)
      {
        c = ColorVolumeMath::FastCbrtUnit(x); // t < 2 here
      }
      else if constexpr (HasFloatCurveTable)
      {
        // Float input and output: FastCbrtUnit where it applies (t < 2, every color up to twice
        // the white's luminance), FastCbrt beyond; on every level.
        c = x < RealType(2) ? ColorVolumeMath::FastCbrtUnit(x) : ColorVolumeMath::FastCbrt(x);
      }
      else
      {
        c = ColorVolumeMath::FastCbrt(x);
      }
      const RealType L = t > eps ? std::fma(RealType(116), c, RealType(-16)) : kappa * t;
      const bool zero = d == RealType(0);
      const RealType divisor = zero ? RealType(1) : d;
      if constexpr (Bounded)
      {
        const RealType s = zero ? RealType(0) : L / divisor;
        Lout[i] = L;
        uout[i] = nu * s;
        vout[i] = nv * s;
      }
      else
      {
        RealType qu, qv;
        if constexpr (InputIsInteger)
        {
          // One division: integer input gives d = 0 or |d| far above the denormals (a sum of
          // three table values times the rows' coefficients; the smallest non-zero value is about
          // 3e-11, a 16-bit code of 1 under gamma 2.2, and a cancellation leaves at least its
          // rounding, some 1e-18), so 1/d is finite.
          const RealType inverse = RealType(1) / divisor;
          qu = zero ? RealType(0) : nu * inverse;
          qv = zero ? RealType(0) : nv * inverse;
        }
        else
        {
          // Two divisions rather than a reciprocal: 1/d overflows for denormal d, nu/d does not.
          qu = zero ? RealType(0) : nu / divisor;
          qv = zero ? RealType(0) : nv / divisor;
        }
        qu = qu < -qmax ? -qmax : (qu > qmax ? qmax : qu);
        qv = qv < -qmax ? -qmax : (qv > qmax ? qmax : qv);
        Lout[i] = L;
        uout[i] = L * qu;
        vout[i] = L * qv;
      }
    }
  }

private:
  ColorProfile m_Profile;
  RealType m_T[3]{};
  RealType m_D[3]{};
  RealType m_NU[3]{};
  RealType m_NV[3]{};
  bool m_Bounded = false;
  bool m_StreamingStores = false;
  std::shared_ptr<const std::vector<RealType>> m_Table;
  std::shared_ptr<const RGBToLuvKernels::EightBitTable> m_TableHalves;
  std::shared_ptr<const ColorVolumeMath::PowerCurveTable> m_PowerCurve;
};
} // end namespace Functor
} // end namespace itk

#endif
