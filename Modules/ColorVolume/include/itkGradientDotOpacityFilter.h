/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkGradientDotOpacityFilter_h
#define itkGradientDotOpacityFilter_h

#include "itkImageToImageFilter.h"
#include "itkColorVolumeMath.h"
#include "itkPixelTraits.h"
#include "itkVector.h"

#include <cstdint>
#include <ostream>

namespace itk
{
/** \class GradientDotOpacityFilterEnums
 * \brief Enums for GradientDotOpacityFilter.
 * \ingroup ColorVolume
 */
class GradientDotOpacityFilterEnums
{
public:
  /** \brief Which of the paper's gradient dot product transfer functions (section 6.3). */
  enum class Mode : uint8_t
  {
    /** eq. 16: max_i (1 - G.G_i), the largest angular change, whatever the magnitude. */
    AngularDifference,
    /** eq. 17: max_i (1 - G.G_i) |g|, the largest angular change weighted by magnitude. */
    WeightedAngularDifference,
    /** eq. 18: max_i (G.G_i) |g|, magnitude where the gradient continues (oriented structure). */
    WeightedAlignment
  };
};

inline std::ostream &
operator<<(std::ostream & out, const GradientDotOpacityFilterEnums::Mode value)
{
  switch (value)
  {
    case GradientDotOpacityFilterEnums::Mode::AngularDifference:
      return out << "itk::GradientDotOpacityFilterEnums::Mode::AngularDifference";
    case GradientDotOpacityFilterEnums::Mode::WeightedAngularDifference:
      return out << "itk::GradientDotOpacityFilterEnums::Mode::WeightedAngularDifference";
    case GradientDotOpacityFilterEnums::Mode::WeightedAlignment:
      return out << "itk::GradientDotOpacityFilterEnums::Mode::WeightedAlignment";
  }
  return out << "INVALID VALUE FOR itk::GradientDotOpacityFilterEnums::Mode";
}

/** \class GradientDotOpacityFilter
 * \brief Opacity from the dot products of neighbouring color distance gradients (Ebert et al.
 * 2002, section 6.3, eq. 16-18).
 *
 * Input: a gradient image, typically ColorDistanceGradientFilter's output (Vector<float, N>,
 * any dimension N). For each pixel with gradient g and unit gradient G = g/|g|, and its 2N face
 * neighbours with unit gradients G_i:
 *
 *   AngularDifference          (eq. 16): max_i (1 - G.G_i)
 *   WeightedAngularDifference  (eq. 17): max_i (1 - G.G_i) |g|
 *   WeightedAlignment          (eq. 18): max_i (G.G_i) |g|      (the default, the paper's favourite)
 *
 * Numerical policy:
 * - A zero-length gradient has no direction. A neighbour with a zero gradient contributes
 *   nothing to the maximum; a pixel with a zero gradient, or with no neighbour that has a
 *   direction, gets opacity 0.
 * - A neighbour outside the image does not exist and contributes nothing (so a size-1 axis, e.g.
 *   a 2-D slice stored as a one-slice volume, changes nothing).
 * - G.G_i is clamped to [-1, 1] against rounding; the output is clamped to >= 0 (eq. 18 is
 *   negative only for gradients pointing apart, which the color distance gradient's
 *   non-negative components never do).
 * - Computation is in the input's component type; |g| is the Euclidean norm of the gradient. No
 *   NaN or Inf for finite input; non-finite gradient components are treated as zero gradients.
 *
 * Output float (or double). Bit-identical for any number of threads and stream divisions, and
 * on every instruction-set level (ColorVolumeMath::Dispatch).
 *
 * Implementation: the unit vector G and |g| of each voxel are computed once into a small ring
 * table (three cross-sections of a band of rows, about 256 KB), then one vectorised loop per
 * line takes the 2N cosines G.G_i of each voxel with its running min and max in registers. The
 * output buffer is reused across updates (ColorVolumeDetail::OutputBufferRecycler).
 *
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage = Image<float, TInputImage::ImageDimension>>
class ITK_TEMPLATE_EXPORT GradientDotOpacityFilter : public ImageToImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(GradientDotOpacityFilter);

  using Self = GradientDotOpacityFilter;
  using Superclass = ImageToImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(GradientDotOpacityFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using InputPixelType = typename InputImageType::PixelType;
  using OutputPixelType = typename OutputImageType::PixelType;
  using OutputImageRegionType = typename OutputImageType::RegionType;
  using RealType = typename PixelTraits<InputPixelType>::ValueType;
  using ModeEnum = GradientDotOpacityFilterEnums::Mode;

  static constexpr unsigned int ImageDimension = TInputImage::ImageDimension;
  static constexpr unsigned int NumberOfComponents = PixelTraits<InputPixelType>::Dimension;
  static_assert(TOutputImage::ImageDimension == ImageDimension, "input and output dimensions differ");
  static_assert(std::is_floating_point<RealType>::value, "gradient components are float or double");

  itkSetEnumMacro(Mode, ModeEnum);
  itkGetEnumMacro(Mode, ModeEnum);

protected:
  GradientDotOpacityFilter();
  ~GradientDotOpacityFilter() override = default;

  /** Pads the requested region by one pixel, cropped to the largest region. */
  void
  GenerateInputRequestedRegion() override;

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
  ModeEnum m_Mode{ ModeEnum::WeightedAlignment };
  ColorVolumeDetail::OutputBufferRecycler<TOutputImage> m_OutputRecycler;
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkGradientDotOpacityFilter.hxx"
#endif

#endif
