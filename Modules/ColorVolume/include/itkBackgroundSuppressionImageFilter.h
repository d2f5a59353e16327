/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkBackgroundSuppressionImageFilter_h
#define itkBackgroundSuppressionImageFilter_h

#include "itkBinaryFunctorImageFilter.h"
#include "itkColorVolumeDispatch.h"
#include "itkColorVolumeImageFilter.h"
#include "itkEmbeddingMediumModel.h"
#include "itkImageScanlineIterator.h"
#include "itkTotalProgressReporter.h"
#include "itkRGBPixel.h"
#include "itkRGBToLuvFunctor.h"
#include "itkVector.h"

#include <cmath>
#include <memory>

namespace itk
{
namespace Functor
{
/** \class BackgroundSuppression
 * \brief An opacity, or 0 where the voxel's color lies within Tolerance (dE*uv, the Euclidean
 * L*u*v* distance) of the background color, or, with a medium model (SetMedium), where the model
 * holds the color (EmbeddingMediumModel::Contains).
 * \ingroup ColorVolume
 */
template <typename TLuvPixel, typename TOpacity>
class BackgroundSuppression
{
public:
  using LuvType = Vector<double, 3>;

  bool
  operator==(const BackgroundSuppression & other) const
  {
    return m_Background == other.m_Background && m_Tolerance == other.m_Tolerance && m_Medium == other.m_Medium;
  }
  bool
  operator!=(const BackgroundSuppression & other) const
  {
    return !(*this == other);
  }

  void
  SetBackground(const LuvType & background)
  {
    m_Background = background;
  }
  const LuvType &
  GetBackground() const
  {
    return m_Background;
  }
  void
  SetTolerance(double tolerance)
  {
    m_Tolerance = tolerance;
    m_Tolerance2 = tolerance * tolerance;
  }
  double
  GetTolerance() const
  {
    return m_Tolerance;
  }

  /** The medium as a model (null: the background color and Tolerance). */
  void
  SetMedium(std::shared_ptr<const EmbeddingMediumModel> medium)
  {
    m_Medium = std::move(medium);
  }
  const std::shared_ptr<const EmbeddingMediumModel> &
  GetMedium() const
  {
    return m_Medium;
  }

  /** An 8-bit sRGB color in L*u*v* (Functor::RGBToLuv). */
  static LuvType
  LuvOf(const RGBPixel<unsigned char> & rgb)
  {
    const auto luv = RGBToLuv<RGBPixel<unsigned char>, Vector<float, 3>>()(rgb);
    LuvType c;
    for (unsigned int k = 0; k < 3; ++k)
    {
      c[k] = luv[k];
    }
    return c;
  }

  inline TOpacity
  operator()(const TLuvPixel & c, const TOpacity & alpha) const
  {
    return m_Medium ? SuppressMedium(c, alpha, *m_Medium)
                    : Suppress(c, alpha, m_Background[0], m_Background[1], m_Background[2], m_Tolerance2);
  }

  static ITK_COLORVOLUME_ALWAYS_INLINE TOpacity
  SuppressMedium(const TLuvPixel & c, const TOpacity & alpha, const EmbeddingMediumModel & medium)
  {
    const double luv[3] = { double(c[0]), double(c[1]), double(c[2]) };
    return medium.Contains(luv) ? TOpacity(0) : alpha;
  }

  static ITK_COLORVOLUME_ALWAYS_INLINE TOpacity
  Suppress(const TLuvPixel & c, const TOpacity & alpha, double L, double u, double v, double tolerance2)
  {
    const double dL = double(c[0]) - L, du = double(c[1]) - u, dv = double(c[2]) - v;
    return (dL * dL + du * du + dv * dv) < tolerance2 ? TOpacity(0) : alpha;
  }

  /** A line of \a n voxels, for ColorVolumeMath::Dispatch. */
  struct LineKernel
  {
    static ITK_COLORVOLUME_ALWAYS_INLINE void
    Run(const TLuvPixel * c, const TOpacity * alpha, TOpacity * out, size_t n, const BackgroundSuppression * self)
    {
      if (self->m_Medium)
      {
        for (size_t i = 0; i < n; ++i)
        {
          out[i] = SuppressMedium(c[i], alpha[i], *self->m_Medium);
        }
        return;
      }
      const double L = self->m_Background[0], u = self->m_Background[1], v = self->m_Background[2];
      const double tolerance2 = self->m_Tolerance2;
      ITK_COLORVOLUME_INDEPENDENT_ITERATIONS
      for (size_t i = 0; i < n; ++i)
      {
        out[i] = Suppress(c[i], alpha[i], L, u, v, tolerance2);
      }
    }
  };

private:
  LuvType m_Background{ LuvType(100.0) };
  double m_Tolerance{ 12.0 };
  double m_Tolerance2{ 144.0 };
  std::shared_ptr<const EmbeddingMediumModel> m_Medium;
};
} // end namespace Functor

/** \class BackgroundSuppressionImageFilter
 * \brief Makes the embedding medium transparent: the opacity (input 2) becomes 0 where the color
 * (input 1, L*u*v*, RGBToLuvImageFilter's output) lies within Tolerance dE*uv of BackgroundColor.
 *
 * A photograph has no opacity of its own, and the medium around a cryosection (gel, or the white
 * of a published stack) would otherwise render as a fog. BackgroundColor is given in L*u*v*
 * (SetBackgroundColor) or as 8-bit sRGB (SetBackgroundRGB); Tolerance (default 12 dE*uv, finite,
 * >= 0) is checked at Update(). The other voxels keep their opacity bit for bit.
 *
 * \ingroup ColorVolume
 */
template <typename TLuvImage, typename TOpacityImage>
class ITK_TEMPLATE_EXPORT BackgroundSuppressionImageFilter
  : public ColorVolumeImageFilter<BinaryFunctorImageFilter<
      TLuvImage,
      TOpacityImage,
      TOpacityImage,
      Functor::BackgroundSuppression<typename TLuvImage::PixelType, typename TOpacityImage::PixelType>>>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(BackgroundSuppressionImageFilter);

  using Self = BackgroundSuppressionImageFilter;
  using FunctorType = Functor::BackgroundSuppression<typename TLuvImage::PixelType, typename TOpacityImage::PixelType>;
  using Superclass =
    ColorVolumeImageFilter<BinaryFunctorImageFilter<TLuvImage, TOpacityImage, TOpacityImage, FunctorType>>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;
  using LuvType = typename FunctorType::LuvType;

  itkNewMacro(Self);
  itkTypeMacro(BackgroundSuppressionImageFilter, BinaryFunctorImageFilter);

  /** The color image (L*u*v*) and the opacity image. */
  void
  SetLuvImage(const TLuvImage * image)
  {
    this->SetInput1(image);
  }
  void
  SetOpacityImage(const TOpacityImage * image)
  {
    this->SetInput2(image);
  }

  void
  SetBackgroundColor(const LuvType & luv)
  {
    if (luv != this->GetFunctor().GetBackground())
    {
      this->GetFunctor().SetBackground(luv);
      this->Modified();
    }
  }
  const LuvType &
  GetBackgroundColor() const
  {
    return this->GetFunctor().GetBackground();
  }
  /** The background as 8-bit sRGB, converted by Functor::RGBToLuv. */
  void
  SetBackgroundRGB(const RGBPixel<unsigned char> & rgb)
  {
    this->SetBackgroundColor(FunctorType::LuvOf(rgb));
  }
  /** The medium as a model (EmbeddingMediumCalculator), in place of the color and Tolerance;
   * null returns to them. */
  void
  SetMediumModel(std::shared_ptr<const EmbeddingMediumModel> medium)
  {
    if (medium != this->GetFunctor().GetMedium())
    {
      this->GetFunctor().SetMedium(std::move(medium));
      this->Modified();
    }
  }
  void
  SetTolerance(double tolerance)
  {
    if (tolerance != this->GetFunctor().GetTolerance())
    {
      this->GetFunctor().SetTolerance(tolerance);
      this->Modified();
    }
  }
  double
  GetTolerance() const
  {
    return this->GetFunctor().GetTolerance();
  }

protected:
  BackgroundSuppressionImageFilter() = default;
  ~BackgroundSuppressionImageFilter() override = default;

  void
  VerifyPreconditions() ITKv5_CONST override
  {
    Superclass::VerifyPreconditions();
    const double tolerance = this->GetTolerance();
    if (!(std::isfinite(tolerance) && tolerance >= 0.0))
    {
      itkExceptionMacro(<< "Tolerance (dE*uv) must be finite and >= 0, got " << tolerance);
    }
    for (unsigned int k = 0; k < 3; ++k)
    {
      if (!std::isfinite(this->GetBackgroundColor()[k]))
      {
        itkExceptionMacro(<< "BackgroundColor must be finite, got " << this->GetBackgroundColor());
      }
    }
  }

  /** Run by run (ColorVolumeDetail::ForEachRun), each one vectorised kernel call (the functor's
   * values); a constant input
   * (SetConstant1/2) takes BinaryFunctorImageFilter's path. */
  void
  DynamicThreadedGenerateData(const typename TOpacityImage::RegionType & region) override
  {
    const auto * luv = dynamic_cast<const TLuvImage *>(ProcessObject::GetInput(0));
    const auto * alpha = dynamic_cast<const TOpacityImage *>(ProcessObject::GetInput(1));
    if (luv == nullptr || alpha == nullptr)
    {
      Superclass::DynamicThreadedGenerateData(region);
      return;
    }
    if (region.GetNumberOfPixels() == 0)
    {
      return;
    }
    TOpacityImage * output = this->GetOutput();
    TotalProgressReporter progress(this, output->GetRequestedRegion().GetNumberOfPixels());
    ColorVolumeDetail::ForEachRun(
      region,
      [&](const typename TOpacityImage::IndexType & index, size_t n) {
        ColorVolumeMath::Dispatch<typename FunctorType::LineKernel>(
          luv->GetBufferPointer() + luv->ComputeOffset(index),
          alpha->GetBufferPointer() + alpha->ComputeOffset(index),
          output->GetBufferPointer() + output->ComputeOffset(index),
          n,
          &this->GetFunctor());
        progress.Completed(n);
      },
      luv,
      alpha,
      static_cast<const TOpacityImage *>(output));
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
    os << indent << "BackgroundColor (L*u*v*): " << this->GetBackgroundColor() << std::endl;
    os << indent << "Tolerance: " << this->GetTolerance() << std::endl;
  }

private:
  ColorVolumeDetail::OutputBufferRecycler<TOpacityImage> m_OutputRecycler;
};
} // end namespace itk

#endif
