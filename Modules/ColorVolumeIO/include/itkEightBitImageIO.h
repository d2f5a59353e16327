/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkEightBitImageIO_h
#define itkEightBitImageIO_h

#include "itkImageIOBase.h"
#include "itkMetaDataObject.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace itk
{
/** \class EightBitImageIO
 * \brief Reads what another ImageIO reads, delivering 8-bit unsigned components scaled from the
 * file's range, for pipelines whose pixels are 8-bit (a photograph's RGB).
 *
 * ITK's ImageFileReader converts a file's components to the output's with a static_cast: 16-bit
 * RGB read into RGBPixel<unsigned char> keeps the low byte (32768 becomes 0), float RGB in [0, 1]
 * becomes 0 or 1, and a NaN is undefined behaviour. Reading through this IO instead gives each
 * component its value on the 8-bit scale, rounded to nearest:
 *
 * - unsigned integers of N bits: round(v * 255 / (2^N - 1)) (16-bit: 32767 -> 127, 32768 -> 128);
 * - signed integers: round(v * 255 / max) for v >= 0, and 0 for v < 0 (OpenImageIO's convention
 *   for signed data: 0 to max is 0 to 1);
 * - float and double: round(255 * clamp(v, 0, 1)), so +inf is 255, -inf and NaN are 0 (counted by
 *   GetNumberOfNonFiniteComponents). When the file declares linear light (OpenImageIO's
 *   "oiio:ColorSpace" "Linear", as OpenEXR does), v is first encoded with the sRGB transfer curve
 *   (IEC 61966-2-1), the encoding 8-bit photographs have.
 * - 8-bit files are read as they are, through the inner IO.
 *
 * Geometry, pixel type, channel count, the metadata dictionary and streaming (CanStreamRead, the
 * streamable region, the IO region) are the inner IO's. The inner IO's whole requested region is
 * read into a temporary buffer of the file's component type, then converted. Reading only.
 *
 * \ingroup ColorVolumeIO
 */
class EightBitImageIO : public ImageIOBase
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(EightBitImageIO);

  using Self = EightBitImageIO;
  using Superclass = ImageIOBase;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(EightBitImageIO, ImageIOBase);

  /** The IO that reads the file. */
  void
  SetInnerIO(ImageIOBase * io)
  {
    m_Inner = io;
  }
  ImageIOBase *
  GetInnerIO() const
  {
    return m_Inner.GetPointer();
  }

  /** The NaN and infinite components met by the reads so far. */
  SizeValueType
  GetNumberOfNonFiniteComponents() const
  {
    return m_NonFinite.load();
  }

  /** Whether components are encoded from linear light with the sRGB curve (known after
   * ReadImageInformation). */
  bool
  GetEncodesLinearLight() const
  {
    return m_Linear;
  }

  bool
  SupportsDimension(unsigned long dimension) override
  {
    return Inner()->SupportsDimension(dimension);
  }

  bool
  CanReadFile(const char * filename) override
  {
    return Inner()->CanReadFile(filename);
  }

  bool
  CanStreamRead() override
  {
    return Inner()->CanStreamRead();
  }

  void
  SetUseStreamedReading(bool use) override
  {
    Superclass::SetUseStreamedReading(use);
    Inner()->SetUseStreamedReading(use);
  }

  ImageIORegion
  GenerateStreamableReadRegionFromRequestedRegion(const ImageIORegion & requested) const override
  {
    return Inner()->GenerateStreamableReadRegionFromRequestedRegion(requested);
  }

  void
  ReadImageInformation() override
  {
    ImageIOBase * inner = Inner();
    inner->SetFileName(this->GetFileName());
    inner->ReadImageInformation();
    const unsigned int dimensions = inner->GetNumberOfDimensions();
    this->SetNumberOfDimensions(dimensions);
    for (unsigned int k = 0; k < dimensions; ++k)
    {
      this->SetDimensions(k, inner->GetDimensions(k));
      this->SetSpacing(k, inner->GetSpacing(k));
      this->SetOrigin(k, inner->GetOrigin(k));
      this->SetDirection(k, inner->GetDirection(k));
    }
    this->SetNumberOfComponents(inner->GetNumberOfComponents());
    this->SetPixelType(inner->GetPixelType());
    this->SetComponentType(IOComponentEnum::UCHAR);
    this->SetMetaDataDictionary(inner->GetMetaDataDictionary());
    std::string colorSpace;
    ExposeMetaData<std::string>(inner->GetMetaDataDictionary(), "oiio:ColorSpace", colorSpace);
    std::transform(colorSpace.begin(), colorSpace.end(), colorSpace.begin(), [](unsigned char c) {
      return static_cast<char>(std::tolower(c));
    });
    const IOComponentEnum c = inner->GetComponentType();
    m_Linear = (c == IOComponentEnum::FLOAT || c == IOComponentEnum::DOUBLE) &&
               (colorSpace == "linear" || colorSpace == "lin_srgb" || colorSpace == "scene_linear");
  }

  void
  Read(void * buffer) override
  {
    ImageIOBase * inner = Inner();
    inner->SetFileName(this->GetFileName());
    inner->SetUseStreamedReading(this->GetUseStreamedReading());
    inner->SetIORegion(this->GetIORegion());
    const IOComponentEnum c = inner->GetComponentType();
    if (c == IOComponentEnum::UCHAR)
    {
      inner->Read(buffer);
      return;
    }
    // The IO region's components (GetImageSizeInComponents counts the whole file's).
    const SizeValueType count = this->GetIORegion().GetNumberOfPixels() * inner->GetNumberOfComponents();
    std::vector<char> raw(count * inner->GetComponentSize());
    inner->Read(raw.data());
    auto * out = static_cast<std::uint8_t *>(buffer);
    switch (c)
    {
      case IOComponentEnum::CHAR:
        return Integers<signed char>(raw.data(), out, count);
      case IOComponentEnum::USHORT:
        return Integers<unsigned short>(raw.data(), out, count);
      case IOComponentEnum::SHORT:
        return Integers<short>(raw.data(), out, count);
      case IOComponentEnum::UINT:
        return Integers<unsigned int>(raw.data(), out, count);
      case IOComponentEnum::INT:
        return Integers<int>(raw.data(), out, count);
      case IOComponentEnum::ULONG:
        return Integers<unsigned long>(raw.data(), out, count);
      case IOComponentEnum::LONG:
        return Integers<long>(raw.data(), out, count);
      case IOComponentEnum::ULONGLONG:
        return Integers<unsigned long long>(raw.data(), out, count);
      case IOComponentEnum::LONGLONG:
        return Integers<long long>(raw.data(), out, count);
      case IOComponentEnum::FLOAT:
        return Reals<float>(raw.data(), out, count);
      case IOComponentEnum::DOUBLE:
        return Reals<double>(raw.data(), out, count);
      default:
        itkExceptionMacro(<< "cannot scale the " << ImageIOBase::GetComponentTypeAsString(c) << " components of "
                          << this->GetFileName() << " to 8 bits");
    }
  }

  bool
  CanWriteFile(const char *) override
  {
    return false;
  }
  void
  WriteImageInformation() override
  {}
  void
  Write(const void *) override
  {
    itkExceptionMacro(<< "EightBitImageIO reads only (" << this->GetFileName() << ")");
  }

  /** The 8-bit value of the real component \a v (the rule above; \a linear: from linear light). */
  static std::uint8_t
  FromReal(double v, bool linear)
  {
    if (!(v > 0.0)) // NaN, -inf, negatives
    {
      return 0;
    }
    if (v >= 1.0)
    {
      return 255;
    }
    if (linear)
    {
      v = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
    }
    return static_cast<std::uint8_t>(std::lround(255.0 * v));
  }

  /** The 8-bit value of the integer component \a v of type \a T. */
  template <typename T>
  static std::uint8_t
  FromInteger(T v)
  {
    if (v <= T(0))
    {
      return 0;
    }
    // Exact in long double for every type up to 64 bits: round half up of v * 255 / max.
    constexpr long double max = static_cast<long double>(std::numeric_limits<T>::max());
    return static_cast<std::uint8_t>(std::floor(static_cast<long double>(v) * 255.0L / max + 0.5L));
  }

protected:
  EightBitImageIO() = default;
  ~EightBitImageIO() override = default;

private:
  ImageIOBase *
  Inner() const
  {
    if (!m_Inner)
    {
      itkExceptionMacro(<< "no inner IO: call SetInnerIO first");
    }
    return m_Inner.GetPointer();
  }

  template <typename T>
  static void
  Integers(const char * raw, std::uint8_t * out, SizeValueType count)
  {
    const T * in = reinterpret_cast<const T *>(raw);
    if (sizeof(T) == 2 && std::is_unsigned<T>::value)
    {
      // 16-bit: round(v / 257) = (v + 128) / 257 in integers, exactly (v * 255 / 65535 = v / 257).
      for (SizeValueType i = 0; i < count; ++i)
      {
        out[i] = static_cast<std::uint8_t>((static_cast<unsigned int>(in[i]) + 128u) / 257u);
      }
      return;
    }
    for (SizeValueType i = 0; i < count; ++i)
    {
      out[i] = FromInteger<T>(in[i]);
    }
  }

  template <typename T>
  void
  Reals(const char * raw, std::uint8_t * out, SizeValueType count)
  {
    const T * in = reinterpret_cast<const T *>(raw);
    SizeValueType nonFinite = 0;
    for (SizeValueType i = 0; i < count; ++i)
    {
      nonFinite += std::isfinite(in[i]) ? 0 : 1;
      out[i] = FromReal(static_cast<double>(in[i]), m_Linear);
    }
    m_NonFinite += nonFinite;
  }

  ImageIOBase::Pointer m_Inner;
  bool m_Linear{ false };
  std::atomic<SizeValueType> m_NonFinite{ 0 };
};
} // end namespace itk

#endif
