/*=========================================================================
 *
 *  Fuzz target: itk::OpenImageIOImageIO. The first byte picks the file name's extension (which
 *  picks OpenImageIO's plugin: PNG, JPEG, TIFF, OpenEXR, BMP, Targa, PNM, HDR); the rest is the
 *  file. Every readable image (a multi-page TIFF or EXR as a volume) is read (up to 64 MB of
 *  pixels), written back through the IO to the same format and read again, which must give the
 *  same size. Bad files must throw
 *  itk::ExceptionObject, never crash.
 *
 *=========================================================================*/
#include "ColorVolumeFuzzCommon.h"

#include "itkOpenImageIOImageIO.h"

namespace
{
bool
ReadAll(const std::string & path, itk::OpenImageIOImageIO * io, std::vector<char> & pixels)
{
  io->SetFileName(path);
  if (!io->CanReadFile(path.c_str()))
  {
    return false;
  }
  try
  {
    io->ReadImageInformation();
    const itk::SizeValueType bytes = io->GetImageSizeInBytes();
    if (bytes == 0 || bytes > (64u << 20) || io->GetNumberOfDimensions() < 2 || io->GetNumberOfDimensions() > 3)
    {
      return false;
    }
    pixels.assign(bytes, 0);
    io->Read(pixels.data());
    return true;
  }
  catch (const itk::ExceptionObject &)
  {
    return false;
  }
}
} // namespace

extern "C" int
LLVMFuzzerInitialize(int *, char ***)
{
  ColorVolumeFuzz::Initialize();
  return 0;
}

extern "C" int
LLVMFuzzerTestOneInput(const uint8_t * data, size_t size)
{
  if (size < 1)
  {
    return 0;
  }
  static const char * const extensions[] = { ".png", ".jpg", ".tif", ".exr", ".bmp", ".tga", ".ppm", ".hdr" };
  const std::string ext = extensions[data[0] % 8];
  const std::string path = ColorVolumeFuzz::ScratchFolder() + "/image" + ext;
  ColorVolumeFuzz::WriteFile(path, data + 1, size - 1);
  auto io = itk::OpenImageIOImageIO::New();
  std::vector<char> pixels;
  if (!ReadAll(path, io, pixels))
  {
    return 0;
  }
  // Write it back and read it again.
  const std::string copy = ColorVolumeFuzz::ScratchFolder() + "/copy" + ext;
  auto writer = itk::OpenImageIOImageIO::New();
  writer->SetFileName(copy);
  const unsigned int dimensions = io->GetNumberOfDimensions();
  writer->SetNumberOfDimensions(dimensions);
  for (unsigned int k = 0; k < dimensions; ++k)
  {
    writer->SetDimensions(k, io->GetDimensions(k));
    writer->SetSpacing(k, io->GetSpacing(k));
    writer->SetOrigin(k, io->GetOrigin(k));
  }
  writer->SetNumberOfComponents(io->GetNumberOfComponents());
  writer->SetPixelType(io->GetPixelType());
  writer->SetComponentType(io->GetComponentType());
  try
  {
    writer->Write(pixels.data());
  }
  catch (const itk::ExceptionObject &)
  {
    return 0; // a format that cannot hold these pixels (e.g. float in BMP) says so
  }
  auto again = itk::OpenImageIOImageIO::New();
  std::vector<char> back;
  ColorVolumeFuzz::Require(ReadAll(copy, again, back), "the image written back reads again");
  ColorVolumeFuzz::Require(again->GetNumberOfDimensions() == dimensions, "the image written back has its pages");
  for (unsigned int k = 0; k < dimensions; ++k)
  {
    ColorVolumeFuzz::Require(again->GetDimensions(k) == io->GetDimensions(k),
                             "the image written back has the same size");
  }
  return 0;
}
