/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRenderingFileWriter_h
#define itkRenderingFileWriter_h

#include "itkAtomicImageFileWriter.h"
#include "itkCastImageFilter.h"
#include "itkRGBAPixel.h"
#include "itkStraightAlphaImageFilter.h"
#include "itkUnaryFunctorImageFilter.h"

#include <string>
#include <type_traits>
#include <vector>

namespace itk
{
/** How a file format stores RGBA (RenderingAlphaConvention). */
enum class RenderingAlphaEnum : uint8_t
{
  Straight8,       ///< 8-bit unassociated color (PNG, TIFF, BMP, TGA, JPEG's color)
  AssociatedFloat, ///< float associated (premultiplied) color (OpenEXR)
  Premultiplied8   ///< 8-bit premultiplied color, as the ray caster's RGBAPixel output (MetaImage, NRRD,
                   ///< NIfTI, VTK: volume formats that declare no alpha convention)
};

/** The alpha convention a rendering is written in to \a path, by its extension. */
inline RenderingAlphaEnum
RenderingAlphaConvention(const std::string & path)
{
  const std::string ext = AtomicWriteDetail::LowerExtension(path);
  if (ext == ".exr")
  {
    return RenderingAlphaEnum::AssociatedFloat;
  }
  const std::string lower = AtomicWriteDetail::LowerExtension(path.substr(0, path.size() - ext.size())) + ext;
  for (const char * volume : { ".mha", ".mhd", ".nrrd", ".nhdr", ".nii", ".nii.gz", ".vtk", ".hdr", ".img" })
  {
    if (ext == volume || lower == volume)
    {
      return RenderingAlphaEnum::Premultiplied8;
    }
  }
  return RenderingAlphaEnum::Straight8;
}

namespace Functor
{
/** Float premultiplied RGBA to 8-bit premultiplied RGBA: each component clamped to [0, 1] and
 * rounded to the nearest code (non-finite: 0), as the ray caster rounds its RGBAPixel output. */
template <typename TInput, typename TOutput>
class RoundRGBA
{
public:
  bool
  operator==(const RoundRGBA &) const
  {
    return true;
  }
  bool
  operator!=(const RoundRGBA &) const
  {
    return false;
  }
  TOutput
  operator()(const TInput & in) const
  {
    TOutput out;
    for (unsigned int c = 0; c < 4; ++c)
    {
      const double v = std::isfinite(double(in[c])) ? std::min(std::max(double(in[c]), 0.0), 1.0) : 0.0;
      out[c] = static_cast<typename TOutput::ValueType>(std::lround(v * 255.0));
    }
    return out;
  }
};
} // namespace Functor

/** Writes a rendering of premultiplied float RGBA in [0, 1] (ColorVolumeRayCastImageFilter with an
 * RGBAPixel<float> output) to \a path atomically (AtomicImageFileWriter), in the alpha convention
 * its format declares (RenderingAlphaConvention): straight 8-bit color (the nearest code to C / A)
 * in PNG, TIFF (through OpenImageIO, whose ExtraSamples tag says unassociated) and the other 8-bit
 * picture formats, which viewers composite as unassociated;
 * associated float in OpenEXR, whose specification makes color premultiplied; 8-bit
 * premultiplied, as the caster's own 8-bit output, in volume formats. */
template <typename TImage>
void
WriteRenderingAtomically(const TImage * premultiplied, const std::string & path)
{
  using FloatPixel = typename TImage::PixelType;
  static_assert(std::is_floating_point<typename FloatPixel::ValueType>::value, "a float RGBA rendering");
  using ByteImage = Image<RGBAPixel<unsigned char>, TImage::ImageDimension>;
  switch (RenderingAlphaConvention(path))
  {
    case RenderingAlphaEnum::AssociatedFloat:
      WriteImageFileAtomically(premultiplied, path);
      return;
    case RenderingAlphaEnum::Premultiplied8: {
      auto round = UnaryFunctorImageFilter<TImage,
                                           ByteImage,
                                           Functor::RoundRGBA<FloatPixel, typename ByteImage::PixelType>>::New();
      round->SetInput(premultiplied);
      round->Update();
      WriteImageFileAtomically(round->GetOutput(), path);
      return;
    }
    case RenderingAlphaEnum::Straight8: {
      auto straight = StraightAlphaImageFilter<TImage, ByteImage>::New();
      straight->SetInput(premultiplied);
      straight->Update();
      auto writer = AtomicImageFileWriter<ByteImage>::New();
      writer->SetInput(straight->GetOutput());
      writer->SetFileName(path);
      writer->SetUseCompression(true);
      const std::string ext = AtomicWriteDetail::LowerExtension(path);
      if (ext == ".tif" || ext == ".tiff")
      {
        // ITK's TIFF writer tags 4 channels as associated alpha; OpenImageIO tags them unassociated.
        writer->SetImageIO(OpenImageIOImageIO::New());
      }
      writer->Update();
      return;
    }
  }
}

/** The file WriteRenderingAtomically writes to \a name, made in memory: the same bytes, for a
 * picture format OpenImageIO writes into memory (PNG, JPEG, TIFF, OpenEXR); \a name only names
 * the format. \a pngLevel: zlib's level 1-9 for PNG (0: the writer's default, as in the file). */
template <typename TImage>
std::vector<unsigned char>
EncodeRendering(const TImage * premultiplied, const std::string & name, int pngLevel = 0)
{
  using FloatPixel = typename TImage::PixelType;
  static_assert(std::is_floating_point<typename FloatPixel::ValueType>::value, "a float RGBA rendering");
  using ByteImage = Image<RGBAPixel<unsigned char>, TImage::ImageDimension>;
  std::vector<unsigned char> bytes;
  auto io = OpenImageIOImageIO::New();
  io->SetMemoryOutput(&bytes);
  io->SetPNGCompressionLevel(pngLevel);
  const auto write = [&](auto * image) {
    using ImageType = std::remove_const_t<std::remove_pointer_t<decltype(image)>>;
    auto writer = ImageFileWriter<ImageType>::New();
    writer->SetInput(image);
    writer->SetFileName(name);
    writer->SetImageIO(io);
    writer->SetUseCompression(true);
    writer->Update();
  };
  switch (RenderingAlphaConvention(name))
  {
    case RenderingAlphaEnum::AssociatedFloat:
      write(premultiplied);
      break;
    case RenderingAlphaEnum::Straight8: {
      auto straight = StraightAlphaImageFilter<TImage, ByteImage>::New();
      straight->SetInput(premultiplied);
      straight->Update();
      write(straight->GetOutput());
      break;
    }
    case RenderingAlphaEnum::Premultiplied8:
      itkGenericExceptionMacro(<< "EncodeRendering: " << name << " is a volume format; it encodes picture formats");
  }
  return bytes;
}
} // end namespace itk

#endif
