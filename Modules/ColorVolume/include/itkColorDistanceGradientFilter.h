/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorDistanceGradientFilter_h
#define itkColorDistanceGradientFilter_h

#include "itkColorDistanceGradientKernels.h"
#include "itkColorVolumeImageFilter.h"
#include "itkFixedArray.h"
#include "itkPixelTraits.h"
#include "itkVector.h"

namespace itk
{
/** \class ColorDistanceGradientFilter
 * \brief The color distance gradient (Ebert et al. 2002, section 5, eq. 10-12).
 *
 * For each axis k the output's component k is the Euclidean color distance between the two
 * neighbours of the pixel along that axis:
 *
 *   grad_k(x) = sqrt( sum_c (w_c (C_c(x + e_k) - C_c(x - e_k)))^2 ) * s_k        (eq. 10)
 *
 * with C the input pixel's components. RGB input gives the paper's RGB variant (eq. 12), L*u*v*
 * input (RGBToLuvImageFilter) the Luv variant (eq. 11, the CIE 1976 color difference). Any
 * fixed-length pixel (RGBPixel, Vector, ...) or a scalar pixel works, in any dimension. The
 * magnitude (eq. 14/15) is ITK's VectorMagnitudeImageFilter applied to this output.
 *
 * Parameters:
 * - ChannelWeights w_c (default 1): each channel's difference is multiplied by its weight before
 *   the distance is taken, i.e. the color space's axes are scaled. Weights (1, 0, 0) on L*u*v*
 *   give the achromatic distance |dL*|, (0, 1, 1) the chromatic one (section 4.1).
 * - UseImageSpacing (default off, as in the paper): s_k = 1 / (2 spacing_k), a central-difference
 *   derivative per millimetre; off, s_k = 1, the raw distance of eq. 10.
 *
 * Boundaries: zero-flux Neumann, i.e. a neighbour beyond the image is the pixel itself, so a
 * size-1 axis gives 0 on that axis.
 *
 * Non-finite input (the toolkit's policy: a non-finite value carries no information): a component
 * difference that is not finite (NaN or Inf in either neighbour) counts as 0, so such a voxel adds
 * no edge; a distance that overflows saturates at the type's maximum (after the spacing scale
 * too). The output is always finite.
 *
 * The input is read in place (no float copy of the volume): each thread walks its region's
 * scanlines with raw pointer offsets (neighbours clamped to the buffered region per line; a
 * line's two ends one by one, except in the AVX-512 kernel below), in 3-D in bands of rows through every slice so that
 * rows are still in cache when they are read again as the next slices' neighbours; 3-component float input with float
 * output on AVX-512 takes the differences on the interleaved pixels in blocks of 16 that cover the whole line (its
 * clamped ends included), fetches the next slice's line ahead in software and, for an output beyond 32 MB, computes
 * each line into a buffer in the first-level cache and writes it out with streaming stores. The output buffer is reused
 * across updates (ColorVolumeRecycledOutputImageFilter). The same operations in the same order everywhere, so the
 * output is bit-identical for any number of threads, stream divisions and instruction sets. Differences are taken in
 * the output's component type.
 *
 * \ingroup ColorVolume
 */
template <typename TInputImage,
          typename TOutputImage = Image<Vector<float, TInputImage::ImageDimension>, TInputImage::ImageDimension>>
class ITK_TEMPLATE_EXPORT ColorDistanceGradientFilter
  : public ColorVolumeRecycledOutputImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ColorDistanceGradientFilter);

  using Self = ColorDistanceGradientFilter;
  using Superclass = ColorVolumeRecycledOutputImageFilter<TInputImage, TOutputImage>;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(ColorDistanceGradientFilter, ImageToImageFilter);

  using InputImageType = TInputImage;
  using OutputImageType = TOutputImage;
  using InputPixelType = typename InputImageType::PixelType;
  using OutputPixelType = typename OutputImageType::PixelType;
  using OutputImageRegionType = typename OutputImageType::RegionType;
  using OutputIndexType = typename OutputImageType::IndexType;
  using RealType = typename PixelTraits<OutputPixelType>::ValueType;

  static constexpr unsigned int ImageDimension = TInputImage::ImageDimension;
  static constexpr unsigned int NumberOfComponents = PixelTraits<InputPixelType>::Dimension;

  static_assert(TOutputImage::ImageDimension == ImageDimension, "input and output dimensions differ");
  static_assert(PixelTraits<OutputPixelType>::Dimension == ImageDimension,
                "output pixel needs one component per image axis");
  static_assert(std::is_floating_point<RealType>::value, "output components are float or double");

  using WeightsType = FixedArray<double, NumberOfComponents>;

  /** Per-channel weights (default all 1). */
  itkSetMacro(ChannelWeights, WeightsType);
  itkGetConstReferenceMacro(ChannelWeights, WeightsType);

  /** Divide each axis' distance by 2 x spacing (default off, as in the paper). */
  itkSetMacro(UseImageSpacing, bool);
  itkGetConstMacro(UseImageSpacing, bool);
  itkBooleanMacro(UseImageSpacing);

protected:
  ColorDistanceGradientFilter();
  ~ColorDistanceGradientFilter() override = default;

  void
  VerifyPreconditions() ITKv5_CONST override;

  /** Checks the input spacing when UseImageSpacing is on (after the input's information is known). */
  void
  VerifyInputInformation() ITKv5_CONST override;

  void
  DynamicThreadedGenerateData(const OutputImageRegionType & outputRegionForThread) override;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  /** What every line of a work unit shares: the input, its buffered region's bounds and strides,
   * the work unit's x range, weights and scales. */
  struct LineContext
  {
    const InputImageType * input;
    const InputPixelType * inBuffer;
    OffsetValueType strides[ImageDimension];
    IndexValueType firstIndex[ImageDimension];
    IndexValueType lastIndex[ImageDimension];
    IndexValueType x0, x1;
    RealType weights[NumberOfComponents];
    RealType scale[ImageDimension];
    bool avx512; // the AVX-512 line kernel applies and runs
  };

  LineContext
  MakeLineContext(const OutputImageRegionType & region) const;

  /** Voxels [xa, xb] of the line through \a index (whose index[0] is the work unit's x0), written
   * from \a out. */
  static void
  ComputeLine(const LineContext & context,
              const OutputIndexType & index,
              IndexValueType xa,
              IndexValueType xb,
              OutputPixelType * out);

  WeightsType m_ChannelWeights{ WeightsType::Filled(1.0) };
  bool m_UseImageSpacing{ false };
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkColorDistanceGradientFilter.hxx"
#endif

#endif
