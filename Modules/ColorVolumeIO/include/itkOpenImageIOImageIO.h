/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkOpenImageIOImageIO_h
#define itkOpenImageIOImageIO_h

#include "itkImageIOBase.h"
#include "itkMetaDataObject.h"
#include "itkObjectFactoryBase.h"
#include "itkVersion.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace itk
{
/** \class OpenImageIOImageIO
 * \brief Reads and writes 2-D images through OpenImageIO: JPEG, PNG (palette PNGs are expanded to
 * RGB), 8/16-bit and float TIFF, half/float OpenEXR, and every other format OpenImageIO has a
 * plugin for.
 *
 * Pixels: 1 channel -> scalar, 3 -> RGB, 4 -> RGBA, other counts -> vector; components keep their
 * type (uint8, uint16, int16, uint32, int32, float, double; half is read as float).
 *
 * Geometry, where the format has it: spacing from the resolution (XResolution/YResolution with
 * ResolutionUnit inch or cm: spacing in mm = 25.4 / dpi or 10 / dpcm) and written back the same
 * way; OpenEXR (which keeps arbitrary attributes) also carries the exact spacing and origin in
 * "itk:spacing" and "itk:origin". Without them spacing is 1 and origin 0, as with ITK's own IOs.
 *
 * Alpha: values are read and written as stored, never premultiplied or divided by alpha (OpenImageIO's
 * "oiio:UnassociatedAlpha"), the same values ITK's own PNG and TIFF IOs give, so an RGBA image
 * round-trips bit-identically. (By default OpenImageIO premultiplies PNG colors by alpha on read and
 * divides them by alpha on write.)
 *
 * Volumes: a file of several pages (subimages: a multi-page TIFF, a multi-part OpenEXR) of one
 * size, channel count and format is read as a 3-D image, page k as slice z = k (spacing 1 along
 * z); pages that differ throw, naming the page. A 3-D image is written as such pages where the
 * format holds several (TIFF, OpenEXR). Volume images (a `depth` above 1) are refused. An
 * unreadable or corrupt file throws an ExceptionObject naming the file and OpenImageIO's reason.
 *
 * Color space: OpenImageIO's "oiio:ColorSpace" (OpenEXR's "Linear", PNG's "sRGB") is kept in the
 * metadata dictionary under that name.
 *
 * Register it for every reader and writer with OpenImageIOImageIOFactory::RegisterOneFactory().
 * \ingroup ColorVolumeIO
 */
class OpenImageIOImageIO : public ImageIOBase
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(OpenImageIOImageIO);

  using Self = OpenImageIOImageIO;
  using Superclass = ImageIOBase;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(OpenImageIOImageIO, ImageIOBase);

  bool
  SupportsDimension(unsigned long dimension) override
  {
    return dimension == 2 || dimension == 3;
  }

  bool
  CanReadFile(const char * filename) override
  {
    if (filename == nullptr || *filename == '\0')
    {
      return false;
    }
    auto in = OIIO::ImageInput::open(filename);
    if (!in)
    {
      OIIO::geterror(); // clear OpenImageIO's global error
      return false;
    }
    const bool ok = in->spec().depth <= 1 && in->spec().width > 0 && in->spec().height > 0;
    in->close();
    return ok;
  }

  void
  ReadImageInformation() override
  {
    auto in = OpenInput();
    const OIIO::ImageSpec spec = in->spec();
    const unsigned int pages = CountPages(*in, spec);
    this->SetNumberOfDimensions(pages > 1 ? 3 : 2);
    this->SetDimensions(0, static_cast<unsigned int>(spec.width));
    this->SetDimensions(1, static_cast<unsigned int>(spec.height));
    double spacing[2] = { 1.0, 1.0 };
    double origin[2] = { 0.0, 0.0 };
    ReadGeometry(spec, spacing, origin);
    for (unsigned int k = 0; k < 2; ++k)
    {
      this->SetSpacing(k, spacing[k]);
      this->SetOrigin(k, origin[k]);
    }
    if (pages > 1)
    {
      this->SetDimensions(2, pages);
      this->SetSpacing(2, 1.0);
      this->SetOrigin(2, 0.0);
    }
    this->SetNumberOfComponents(static_cast<unsigned int>(spec.nchannels));
    this->SetPixelType(spec.nchannels == 1   ? IOPixelEnum::SCALAR
                       : spec.nchannels == 3 ? IOPixelEnum::RGB
                       : spec.nchannels == 4 ? IOPixelEnum::RGBA
                                             : IOPixelEnum::VECTOR);
    this->SetComponentType(ComponentFromOIIO(spec.format));
    const std::string colorSpace = spec.get_string_attribute("oiio:ColorSpace");
    if (!colorSpace.empty())
    {
      EncapsulateMetaData<std::string>(this->GetMetaDataDictionary(), "oiio:ColorSpace", colorSpace);
    }
    in->close();
  }

  void
  Read(void * buffer) override
  {
    auto in = OpenInput();
    const OIIO::ImageSpec spec = in->spec();
    const unsigned int pages = this->GetNumberOfDimensions() > 2 ? this->GetDimensions(2) : 1;
    const OIIO::TypeDesc type = ComponentToOIIO(this->GetComponentType());
    const size_t pageBytes = size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels) * type.size();
    for (unsigned int page = 0; page < pages; ++page)
    {
      if (page > 0)
      {
        SeekPage(*in, spec, page);
      }
      // A scanline file in the buffer's own format is decoded straight into it: OpenImageIO 2.4's
      // read_image and read_scanlines convert through a temporary of up to 64 MiB per call, mapped
      // and faulted in afresh for every slice of a stack (half the time of a JPEG slice's read).
      char * into = static_cast<char *>(buffer) + page * pageBytes;
      const OIIO::ImageSpec & now = in->spec();
      const bool native = now.tile_width == 0 && now.depth <= 1 && now.format == type && now.channelformats.empty();
      if (!(native ? in->read_native_scanlines(int(page), 0, now.y, now.y + now.height, 0, into)
                   : in->read_image(int(page), 0, 0, now.nchannels, type, into)))
      {
        const std::string why = in->geterror();
        itkExceptionMacro(<< "cannot read the pixels of " << this->GetFileName()
                          << (pages > 1 ? " page " + std::to_string(page) : std::string()) << ": " << why);
      }
    }
    in->close();
  }

  bool
  CanWriteFile(const char * filename) override
  {
    if (filename == nullptr || *filename == '\0')
    {
      return false;
    }
    auto out = OIIO::ImageOutput::create(filename);
    OIIO::geterror();
    return out != nullptr;
  }

  void
  WriteImageInformation() override
  {}

  /** Write into \a buffer (replacing its contents) instead of the file, which then only names
   * the format (OpenImageIO's IOVecOutput; formats whose plugin supports "ioproxy": PNG, JPEG,
   * OpenEXR, TIFF, ...); nullptr: write the file. The buffer is the caller's. */
  void
  SetMemoryOutput(std::vector<unsigned char> * buffer)
  {
    m_MemoryOutput = buffer;
  }
  /** zlib's level 1-9 for PNG (fast to small); 0: OpenImageIO's default (6). */
  itkSetClampMacro(PNGCompressionLevel, int, 0, 9);
  itkGetConstMacro(PNGCompressionLevel, int);

  void
  Write(const void * buffer) override
  {
    const unsigned int dimensions = this->GetNumberOfDimensions();
    const unsigned int pages = dimensions == 3 ? this->GetDimensions(2) : 1;
    if (dimensions != 2 && dimensions != 3)
    {
      itkExceptionMacro(<< "OpenImageIO writes 2-D images and 3-D ones as pages; " << this->GetFileName() << " has "
                        << dimensions << " dimensions");
    }
    auto out = OIIO::ImageOutput::create(this->GetFileName());
    if (!out)
    {
      itkExceptionMacro(<< "no OpenImageIO writer for " << this->GetFileName() << ": " << OIIO::geterror());
    }
    if (pages > 1 && !out->supports("multiimage"))
    {
      itkExceptionMacro(<< "cannot write a volume of " << pages << " slices to " << this->GetFileName() << ": its "
                        << out->format_name() << " format holds one image");
    }
    const OIIO::TypeDesc type = ComponentToOIIO(this->GetComponentType());
    OIIO::ImageSpec spec(static_cast<int>(this->GetDimensions(0)),
                         static_cast<int>(this->GetDimensions(1)),
                         static_cast<int>(this->GetNumberOfComponents()),
                         type);
    // Resolution in pixels per cm from the spacing in mm; EXR also keeps the exact geometry.
    spec.attribute("ResolutionUnit", "cm");
    spec.attribute("XResolution", static_cast<float>(10.0 / this->GetSpacing(0)));
    spec.attribute("YResolution", static_cast<float>(10.0 / this->GetSpacing(1)));
    // OpenImageIO's TIFF plugin derives YResolution = XResolution * PixelAspectRatio.
    spec.attribute("PixelAspectRatio", static_cast<float>(this->GetSpacing(0) / this->GetSpacing(1)));
    const float spacing[2] = { static_cast<float>(this->GetSpacing(0)), static_cast<float>(this->GetSpacing(1)) };
    const float origin[2] = { static_cast<float>(this->GetOrigin(0)), static_cast<float>(this->GetOrigin(1)) };
    spec.attribute("itk:spacing", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 2), spacing);
    spec.attribute("itk:origin", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 2), origin);
    // Store the values as given: no division of the colors by alpha.
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (this->GetUseCompression())
    {
      spec.attribute("compression", "zip");
    }
    if (m_PNGCompressionLevel > 0)
    {
      spec.attribute("png:compressionLevel", m_PNGCompressionLevel);
    }
    std::unique_ptr<OIIO::Filesystem::IOVecOutput> memory;
    if (m_MemoryOutput)
    {
      if (!out->supports("ioproxy"))
      {
        itkExceptionMacro(<< "OpenImageIO's " << out->format_name() << " writer cannot write into memory");
      }
      m_MemoryOutput->clear();
      memory = std::make_unique<OIIO::Filesystem::IOVecOutput>(*m_MemoryOutput);
      void * proxy = memory.get();
      spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    }
    const std::vector<OIIO::ImageSpec> specs(pages, spec);
    const size_t pageBytes = size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels) * type.size();
    bool ok =
      pages > 1 ? out->open(this->GetFileName(), int(pages), specs.data()) : out->open(this->GetFileName(), spec);
    for (unsigned int page = 0; ok && page < pages; ++page)
    {
      ok = (page == 0 || out->open(this->GetFileName(), spec, OIIO::ImageOutput::AppendSubimage)) &&
           out->write_image(type, static_cast<const char *>(buffer) + page * pageBytes);
    }
    if (!ok || !out->close())
    {
      const std::string why = out->geterror();
      itkExceptionMacro(<< "cannot write " << this->GetFileName() << ": " << why);
    }
  }

protected:
  OpenImageIOImageIO()
  {
    for (const char * e : { ".jpg", ".jpeg", ".png", ".tif", ".tiff", ".exr", ".bmp", ".tga", ".pnm", ".ppm", ".hdr" })
    {
      this->AddSupportedReadExtension(e);
      this->AddSupportedWriteExtension(e);
    }
  }
  ~OpenImageIOImageIO() override = default;

private:
  std::vector<unsigned char> * m_MemoryOutput{ nullptr };
  int m_PNGCompressionLevel{ 0 };

  std::unique_ptr<OIIO::ImageInput>
  OpenInput() const
  {
    // Read the values as stored: no premultiplication of the colors by alpha.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(this->GetFileName(), &config);
    if (!in)
    {
      itkExceptionMacro(<< "cannot read " << this->GetFileName() << ": " << OIIO::geterror());
    }
    if (in->spec().depth > 1)
    {
      itkExceptionMacro(<< this->GetFileName() << " is a volume image; read it with ImageSeriesReader");
    }
    return in;
  }

  /** The number of pages of \a in (1 for an image of one), each checked against the first. */
  unsigned int
  CountPages(OIIO::ImageInput & in, const OIIO::ImageSpec & first) const
  {
    unsigned int pages = 1;
    while (in.seek_subimage(int(pages), 0))
    {
      CheckPage(in.spec(), first, pages);
      ++pages;
    }
    in.geterror(); // seeking past the last page sets an error
    return pages;
  }

  void
  SeekPage(OIIO::ImageInput & in, const OIIO::ImageSpec & first, unsigned int page) const
  {
    if (!in.seek_subimage(int(page), 0))
    {
      const std::string why = in.geterror();
      itkExceptionMacro(<< "cannot read page " << page << " of " << this->GetFileName() << ": " << why);
    }
    CheckPage(in.spec(), first, page);
  }

  void
  CheckPage(const OIIO::ImageSpec & spec, const OIIO::ImageSpec & first, unsigned int page) const
  {
    if (spec.width != first.width || spec.height != first.height || spec.nchannels != first.nchannels ||
        ComponentFromOIIO(spec.format) != ComponentFromOIIO(first.format) || spec.depth > 1)
    {
      itkExceptionMacro(<< this->GetFileName() << " page " << page << " is " << spec.width << "x" << spec.height
                        << " with " << spec.nchannels << " " << spec.format << " channels, page 0 is " << first.width
                        << "x" << first.height << " with " << first.nchannels << " " << first.format
                        << " channels: the pages of a volume are one size and format");
    }
  }

  static void
  ReadGeometry(const OIIO::ImageSpec & spec, double spacing[2], double origin[2])
  {
    // Exact geometry (OpenEXR keeps it, as a float[2] or V2f attribute).
    const auto pair = [&spec](const char * name) -> const float * {
      const OIIO::ParamValue * p = spec.find_attribute(name);
      return (p && p->type().basetype == OIIO::TypeDesc::FLOAT && p->type().basevalues() == 2)
               ? static_cast<const float *>(p->data())
               : nullptr;
    };
    const float * s = pair("itk:spacing");
    const float * o = pair("itk:origin");
    if (s && o)
    {
      const float * sv = s;
      const float * ov = o;
      if (sv[0] > 0 && sv[1] > 0 && std::isfinite(sv[0]) && std::isfinite(sv[1]))
      {
        spacing[0] = sv[0];
        spacing[1] = sv[1];
      }
      if (std::isfinite(ov[0]) && std::isfinite(ov[1]))
      {
        origin[0] = ov[0];
        origin[1] = ov[1];
      }
      return;
    }
    const std::string unit = spec.get_string_attribute("ResolutionUnit");
    const double x = spec.get_float_attribute("XResolution", 0.0f);
    const double y = spec.get_float_attribute("YResolution", 0.0f);
    double mmPerUnit = 0.0;
    if (unit == "in" || unit == "inch")
    {
      mmPerUnit = 25.4;
    }
    else if (unit == "cm")
    {
      mmPerUnit = 10.0;
    }
    else if (unit == "m" || unit == "meter")
    {
      mmPerUnit = 1000.0;
    }
    if (mmPerUnit > 0.0 && x > 0.0 && y > 0.0 && std::isfinite(x) && std::isfinite(y))
    {
      spacing[0] = mmPerUnit / x;
      spacing[1] = mmPerUnit / y;
    }
  }

  static IOComponentEnum
  ComponentFromOIIO(const OIIO::TypeDesc & t)
  {
    switch (t.basetype)
    {
      case OIIO::TypeDesc::UINT8:
        return IOComponentEnum::UCHAR;
      case OIIO::TypeDesc::INT8:
        return IOComponentEnum::CHAR;
      case OIIO::TypeDesc::UINT16:
        return IOComponentEnum::USHORT;
      case OIIO::TypeDesc::INT16:
        return IOComponentEnum::SHORT;
      case OIIO::TypeDesc::UINT32:
        return IOComponentEnum::UINT;
      case OIIO::TypeDesc::INT32:
        return IOComponentEnum::INT;
      case OIIO::TypeDesc::DOUBLE:
        return IOComponentEnum::DOUBLE;
      default: // half and float
        return IOComponentEnum::FLOAT;
    }
  }

  OIIO::TypeDesc
  ComponentToOIIO(IOComponentEnum c) const
  {
    switch (c)
    {
      case IOComponentEnum::UCHAR:
        return OIIO::TypeDesc::UINT8;
      case IOComponentEnum::CHAR:
        return OIIO::TypeDesc::INT8;
      case IOComponentEnum::USHORT:
        return OIIO::TypeDesc::UINT16;
      case IOComponentEnum::SHORT:
        return OIIO::TypeDesc::INT16;
      case IOComponentEnum::UINT:
        return OIIO::TypeDesc::UINT32;
      case IOComponentEnum::INT:
        return OIIO::TypeDesc::INT32;
      case IOComponentEnum::FLOAT:
        return OIIO::TypeDesc::FLOAT;
      case IOComponentEnum::DOUBLE:
        return OIIO::TypeDesc::DOUBLE;
      default:
        itkExceptionMacro(<< "component type " << c << " cannot be stored by OpenImageIO (" << this->GetFileName()
                          << ")");
    }
  }
};

/** \class OpenImageIOImageIOFactory
 * \brief Creates OpenImageIOImageIO for ITK's image readers and writers.
 * \ingroup ColorVolumeIO
 */
class OpenImageIOImageIOFactory : public ObjectFactoryBase
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(OpenImageIOImageIOFactory);
  using Self = OpenImageIOImageIOFactory;
  using Superclass = ObjectFactoryBase;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  const char *
  GetITKSourceVersion() const override
  {
    return ITK_SOURCE_VERSION;
  }
  const char *
  GetDescription() const override
  {
    return "OpenImageIO ImageIO Factory, allows the loading of any image OpenImageIO reads into ITK";
  }
  itkFactorylessNewMacro(Self);
  itkTypeMacro(OpenImageIOImageIOFactory, ObjectFactoryBase);

  /** Registers the factory once. \a first puts it before ITK's own IOs (so JPEG, PNG and TIFF go
   * through OpenImageIO too); by default it comes after them and adds the formats ITK lacks. */
  static void
  RegisterOneFactory(bool first = false)
  {
    for (auto * f : ObjectFactoryBase::GetRegisteredFactories())
    {
      if (dynamic_cast<OpenImageIOImageIOFactory *>(f))
      {
        return;
      }
    }
    auto factory = OpenImageIOImageIOFactory::New();
    ObjectFactoryBase::RegisterFactory(factory,
                                       first ? ObjectFactoryEnums::InsertionPosition::INSERT_AT_FRONT
                                             : ObjectFactoryEnums::InsertionPosition::INSERT_AT_BACK);
  }

protected:
  OpenImageIOImageIOFactory()
  {
    this->RegisterOverride("itkImageIOBase",
                           "itkOpenImageIOImageIO",
                           "OpenImageIO Image IO",
                           true,
                           CreateObjectFunction<OpenImageIOImageIO>::New());
  }
  ~OpenImageIOImageIOFactory() override = default;
};
} // end namespace itk

#endif
