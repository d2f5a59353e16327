/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkOpacityTransferImageFilter_h
#define itkOpacityTransferImageFilter_h

#include "itkColorVolumeFastMath.h"
#include "itkColorVolumeImageFilter.h"
#include "itkOpacityTransferPower.h"
#include "itkImageScanlineIterator.h"
#include "itkTotalProgressReporter.h"
#include "itkUnaryFunctorImageFilter.h"

#include <cmath>
#include <type_traits>

namespace itk
{
namespace Functor
{
/** \class OpacityTransfer
 * \brief rendered opacity = clamp((alpha * scale)^exponent, 0, 1) (Ebert et al. 2002, eq. 13).
 *
 * A non-positive alpha * scale gives 0 (the power is never taken of a negative base); a value >= 1
 * gives 1; NaN input gives 0 (transparent), +Inf gives 1. The power is
 * ColorVolumeMath::FastPow in double precision (rounded to a float output, the float nearest
 * to the exact power but for values within 1e-13 of a tie; see there), written branch-free so
 * that a line's loop vectorises. TransferLine, the filters' line, takes float lines on AVX-512
 * from ColorVolumeMath::OpacityTransferPower's tables: the same floats, faster.
 * \ingroup ColorVolume
 */
template <typename TInput, typename TOutput>
class OpacityTransfer
{
public:
  bool
  operator==(const OpacityTransfer & other) const
  {
    return m_Scale == other.m_Scale && m_Exponent == other.m_Exponent;
  }
  bool
  operator!=(const OpacityTransfer & other) const
  {
    return !(*this == other);
  }

  void
  SetScale(double s)
  {
    m_Scale = s;
    m_Power = ColorVolumeMath::OpacityTransferPower(m_Scale, m_Exponent);
  }
  double
  GetScale() const
  {
    return m_Scale;
  }
  void
  SetExponent(double e)
  {
    m_Exponent = e;
    m_Power = ColorVolumeMath::OpacityTransferPower(m_Scale, m_Exponent);
  }
  double
  GetExponent() const
  {
    return m_Exponent;
  }

  inline TOutput
  operator()(const TInput & alpha) const
  {
    return m_Exponent == 1.0 ? Linear(static_cast<double>(alpha), m_Scale)
                             : Power(static_cast<double>(alpha), m_Scale, m_Exponent);
  }

  /** eq. 13 with exponent 1: clamp(alpha * scale, 0, 1). */
  static ITK_COLORVOLUME_ALWAYS_INLINE TOutput
  Linear(double alpha, double scale)
  {
    const double a = alpha * scale;
    return static_cast<TOutput>(a > 0.0 ? (a < 1.0 ? a : 1.0) : 0.0); // NaN: 0
  }
  /** eq. 13: clamp((alpha * scale)^exponent, 0, 1), the power taken only of a base in (0, 1). */
  static ITK_COLORVOLUME_ALWAYS_INLINE TOutput
  Power(double alpha, double scale, double exponent)
  {
    const double a = alpha * scale;
    const bool inside = a > 0.0 && a < 1.0; // false for NaN
    const double r = ColorVolumeMath::FastPow(inside ? a : 0.5, exponent);
    return static_cast<TOutput>(inside ? (r < 1.0 ? r : 1.0) : (a >= 1.0 ? 1.0 : 0.0));
  }

  /** A line of \a n values, for ColorVolumeMath::Dispatch (\a in may be \a out). */
  template <bool VPower>
  struct LineKernel
  {
    static ITK_COLORVOLUME_ALWAYS_INLINE void
    Run(const TInput * in, TOutput * out, size_t n, double scale, double exponent)
    {
      ITK_COLORVOLUME_INDEPENDENT_ITERATIONS
      for (size_t i = 0; i < n; ++i)
      {
        out[i] =
          VPower ? Power(static_cast<double>(in[i]), scale, exponent) : Linear(static_cast<double>(in[i]), scale);
      }
    }
  };

  /** out[i] = (*this)(in[i]) for i < n (\a in may be \a out): the line kernels on the
   * dispatched level, or for float lines on AVX-512 OpacityTransferPower's (the same floats). */
  void
  TransferLine(const TInput * in, TOutput * out, size_t n) const
  {
    if (m_Exponent == 1.0)
    {
      ColorVolumeMath::Dispatch<LineKernel<false>>(in, out, n, m_Scale, m_Exponent);
      return;
    }
#if ITK_COLORVOLUME_DISPATCH
    if constexpr (std::is_same<TInput, float>::value && std::is_same<TOutput, float>::value)
    {
      if (m_Power.IsUsable() && ColorVolumeMath::GetInstructionSet() == ColorVolumeMath::InstructionSet::AVX512)
      {
        const double scale = m_Scale, exponent = m_Exponent;
        m_Power.Run(in, out, n, [scale, exponent](float a) { return Power(static_cast<double>(a), scale, exponent); });
        return;
      }
    }
#endif
    ColorVolumeMath::DispatchWide<LineKernel<true>>(in, out, n, m_Scale, m_Exponent);
  }

private:
  double m_Scale{ 1.0 };
  double m_Exponent{ 1.0 };
  ColorVolumeMath::OpacityTransferPower m_Power;
};
} // end namespace Functor

/** \class OpacityTransferImageFilter
 * \brief The paper's final opacity transfer, eq. 13: clamp((alpha * Scale)^Exponent, 0, 1).
 *
 * Scale (default 1, finite, >= 0) controls the overall opaqueness, Exponent (default 1, finite,
 * > 0) the sharpness of the fall-off (larger = sharper). Invalid values are accepted by the
 * setters and rejected at Update() with an exception naming the parameter and its value.
 * Output in [0, 1], never NaN (see Functor::OpacityTransfer).
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage = TInputImage>
class ITK_TEMPLATE_EXPORT OpacityTransferImageFilter
  : public ColorVolumeImageFilter<UnaryFunctorImageFilter<
      TInputImage,
      TOutputImage,
      Functor::OpacityTransfer<typename TInputImage::PixelType, typename TOutputImage::PixelType>>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(OpacityTransferImageFilter);

  using Self = OpacityTransferImageFilter;
  using FunctorType = Functor::OpacityTransfer<typename TInputImage::PixelType, typename TOutputImage::PixelType>;
  using Superclass = ColorVolumeImageFilter<UnaryFunctorImageFilter<TInputImage, TOutputImage, FunctorType>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(OpacityTransferImageFilter, UnaryFunctorImageFilter);

  void
  SetScale(double scale)
  {
    if (scale != this->GetFunctor().GetScale())
    {
      this->GetFunctor().SetScale(scale);
      this->Modified();
    }
  }
  double
  GetScale() const
  {
    return this->GetFunctor().GetScale();
  }
  void
  SetExponent(double exponent)
  {
    if (exponent != this->GetFunctor().GetExponent())
    {
      this->GetFunctor().SetExponent(exponent);
      this->Modified();
    }
  }
  double
  GetExponent() const
  {
    return this->GetFunctor().GetExponent();
  }

protected:
  OpacityTransferImageFilter() = default;
  ~OpacityTransferImageFilter() override = default;

  void
  VerifyPreconditions() ITKv5_CONST override
  {
    Superclass::VerifyPreconditions();
    const double scale = this->GetScale();
    const double exponent = this->GetExponent();
    if (!(std::isfinite(scale) && scale >= 0.0))
    {
      itkExceptionMacro(<< "Scale must be finite and >= 0, got " << scale);
    }
    if (!(std::isfinite(exponent) && exponent > 0.0))
    {
      itkExceptionMacro(<< "Exponent must be finite and > 0, got " << exponent);
    }
  }

  /** Run by run (ColorVolumeDetail::ForEachRun), each one vectorised kernel call (the functor's
   * values, the same bits). */
  void
  DynamicThreadedGenerateData(const typename TOutputImage::RegionType & region) override
  {
    if (region.GetNumberOfPixels() == 0)
    {
      return;
    }
    const FunctorType & functor = this->GetFunctor();
    const TInputImage * input = this->GetInput();
    TOutputImage * output = this->GetOutput();
    TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());
    ColorVolumeDetail::ForEachRun(
      region,
      [&](const typename TOutputImage::IndexType & index, size_t n) {
        const auto * src = input->GetBufferPointer() + input->ComputeOffset(index);
        auto * dst = output->GetBufferPointer() + output->ComputeOffset(index);
        functor.TransferLine(src, dst, n);
        progress.Completed(n);
      },
      input,
      output);
  }

  /** The output's buffer recycled across updates (ColorVolumeDetail::OutputBufferRecycler), unless
   * the filter runs in place. */
  void
  AllocateOutputs() override
  {
    if (this->GetInPlace() && this->CanRunInPlace())
    {
      Superclass::AllocateOutputs();
      return;
    }
    m_OutputRecycler.Allocate(this->GetOutput());
  }

  void
  PrintSelf(std::ostream & os, Indent indent) const override
  {
    Superclass::PrintSelf(os, indent);
    os << indent << "Scale: " << this->GetScale() << std::endl;
    os << indent << "Exponent: " << this->GetExponent() << std::endl;
  }

private:
  ColorVolumeDetail::OutputBufferRecycler<TOutputImage> m_OutputRecycler;
};
} // end namespace itk

#endif
