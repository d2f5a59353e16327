/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRGBToLuvImageFilter_h
#define itkRGBToLuvImageFilter_h

#include "itkColorVolumeImageFilter.h"
#include "itkColorVolumeStreamingStores.h"
#include "itkRGBToLuvFunctor.h"

namespace itk
{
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
 * 8/16-bit input, then a vectorisable loop; for 8-bit input and float output on AVX-512, a
 * hand-vectorised kernel, with byte permutes where the CPU has AVX-512 VBMI, giving the same
 * bits), scanlines that follow each other in memory as one run, so the output is bit-identical
 * for any number of threads and stream divisions (and for the instruction sets, but for the
 * cube root of the bounded float path on AVX-512, see Functor::RGBToLuv). An empty input is an
 * error at Update(); the output buffer is reused across updates (ColorVolumeImageFilter).
 *
 * \sa LuvToRGBImageFilter, ColorProfile
 * \ingroup ColorVolume
 */
template <typename TInputImage, typename TOutputImage>
class ITK_TEMPLATE_EXPORT RGBToLuvImageFilter : public ColorVolumeRecycledOutputImageFilter<TInputImage, TOutputImage>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RGBToLuvImageFilter);

  using Self = RGBToLuvImageFilter;
  using Superclass = ColorVolumeRecycledOutputImageFilter<TInputImage, TOutputImage>;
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
  RGBToLuvImageFilter() = default;
  ~RGBToLuvImageFilter() override = default;

  void
  VerifyPreconditions() ITKv5_CONST override;

  void
  BeforeThreadedGenerateData() override;

  void
  DynamicThreadedGenerateData(const OutputImageRegionType & outputRegionForThread) override;

  void
  PrintSelf(std::ostream & os, Indent indent) const override;

private:
  ColorProfile m_Profile{ ColorProfile::SRGB() };
  FunctorType m_Functor;
};
} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkRGBToLuvImageFilter.hxx"
#endif

#endif
