/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkGradientDotOpacityFilter_h
#define itkGradientDotOpacityFilter_h

#include "itkColorVolumeImageFilter.h"
#include "itkGradientDotOpacityFilterEnums.h"
#include "itkGradientDotOpacityKernels.h"
#include "itkPixelTraits.h"
#include "itkTotalProgressReporter.h"
#include "itkVector.h"

#include <vector>

namespace itk
{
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
 * output buffer is reused across updates (ColorVolumeRecycledOutputImageFilter).
 *
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage = Image<float, TInputImage::ImageDimension>>
class ITK_TEMPLATE_EXPORT GradientDotOpacityFilter
  : public ColorVolumeRecycledOutputImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(GradientDotOpacityFilter);

  using Self = GradientDotOpacityFilter;
  using Superclass = ColorVolumeRecycledOutputImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(GradientDotOpacityFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using InputPixelType = typename InputImageType::PixelType;
  using OutputPixelType = typename OutputImageType::PixelType;
  using OutputImageRegionType = typename OutputImageType::RegionType;
  using OutputIndexType = typename OutputImageType::IndexType;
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

  void
  DynamicThreadedGenerateData(const OutputImageRegionType & outputRegionForThread) override;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  static constexpr unsigned int Z = ImageDimension - 1;
  static constexpr unsigned int C = NumberOfComponents;

  /** The unit vectors and norms of the gradients a band of lines reads: three cross-sections of
   * axis Z of the band's apron, each line a record of C + 1 planes of \a stride cells, and one
   * record of no direction for the lines beyond the image. */
  struct Ring
  {
    OutputImageRegionType apron;
    size_t stride, record, linesPerSection;
    OffsetValueType lineStride[ImageDimension];
    RealType * data;
    RealType * noDirection;
    IndexValueType computedUpTo; // the cross-sections of axis Z computed so far

    /** The record of the line through \a index (its cell for apron.GetIndex(0) - 1 first). */
    RealType *
    RecordOf(const OutputIndexType & index) const;
    /** Cells [first, first + count) of \a rec have no direction. */
    void
    FillNoDirection(RealType * rec, size_t first, size_t count) const;
  };

  Ring
  MakeRing(const OutputImageRegionType & band, size_t stride, std::vector<RealType> & storage) const;
  /** Computes the ring's cross-sections up to \a z (clamped to the apron). */
  void
  ComputeRingThrough(Ring & ring, IndexValueType z) const;
  /** The output of one band of lines. */
  void
  ProcessBand(const OutputImageRegionType & band,
              size_t stride,
              std::vector<RealType> & storage,
              TotalProgressReporter & progress);

  ModeEnum m_Mode{ ModeEnum::WeightedAlignment };
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkGradientDotOpacityFilter.hxx"
#endif

#endif
