/*=========================================================================
 *
 *  Tests of OpenImageIOImageIO: round trips through ITK's reader and writer, palette PNGs,
 *  geometry, the factory, and bad files.
 *
 *=========================================================================*/
#include "itkOpenImageIOImageIO.h"
#include "itkPNGImageIO.h"
#include "itkRGBAPixel.h"
#include "itkRGBPixel.h"

#include "ColorVolumeTestHelpers.h"

#include <fstream>
#include <random>

namespace
{
template <typename TPixel>
typename itk::Image<TPixel, 2>::Pointer
RandomImage(unsigned int w, unsigned int h, unsigned int seed)
{
  std::mt19937 rng(seed);
  return ColorVolumeTest::MakeImage<TPixel, 2>(itk::Size<2>{ { w, h } }, [&](const itk::Index<2> &) {
    TPixel p;
    using C = typename itk::PixelTraits<TPixel>::ValueType;
    for (unsigned int c = 0; c < itk::PixelTraits<TPixel>::Dimension; ++c)
    {
      C v;
      if constexpr (std::is_floating_point<C>::value)
      {
        v = static_cast<C>(std::uniform_real_distribution<double>(-2.0, 5.0)(rng));
      }
      else
      {
        v = static_cast<C>(rng());
      }
      if constexpr (itk::PixelTraits<TPixel>::Dimension == 1)
      {
        p = v;
      }
      else
      {
        p[c] = v;
      }
    }
    return p;
  });
}

/** Writes through OpenImageIOImageIO and reads back through it. */
template <typename TPixel>
typename itk::Image<TPixel, 2>::Pointer
RoundTrip(const itk::Image<TPixel, 2> * image, const std::string & name)
{
  using ImageType = itk::Image<TPixel, 2>;
  const std::string path = ColorVolumeTest::OutputDir() + "/" + name;
  auto writer = itk::ImageFileWriter<ImageType>::New();
  writer->SetInput(image);
  writer->SetFileName(path);
  writer->SetImageIO(itk::OpenImageIOImageIO::New());
  writer->Update();
  auto reader = itk::ImageFileReader<ImageType>::New();
  reader->SetFileName(path);
  reader->SetImageIO(itk::OpenImageIOImageIO::New());
  reader->Update();
  return reader->GetOutput();
}

template <typename TImage>
void
ExpectSamePixels(const TImage * a, const TImage * b, const std::string & what)
{
  ASSERT_EQ(a->GetLargestPossibleRegion().GetSize(), b->GetLargestPossibleRegion().GetSize()) << what;
  EXPECT_TRUE(std::memcmp(a->GetBufferPointer(),
                          b->GetBufferPointer(),
                          a->GetBufferedRegion().GetNumberOfPixels() * sizeof(typename TImage::PixelType)) == 0)
    << what;
}
} // namespace

TEST(OpenImageIOImageIO, RoundTripsKeepEveryValue)
{
  using RGB8 = itk::RGBPixel<unsigned char>;
  using RGB16 = itk::RGBPixel<unsigned short>;
  using RGBF = itk::RGBPixel<float>;
  auto rgb8 = RandomImage<RGB8>(37, 23, 1);
  ExpectSamePixels(rgb8.GetPointer(), RoundTrip(rgb8.GetPointer(), "oiio_rgb8.png").GetPointer(), "8-bit RGB PNG");
  ExpectSamePixels(rgb8.GetPointer(), RoundTrip(rgb8.GetPointer(), "oiio_rgb8.tif").GetPointer(), "8-bit RGB TIFF");
  auto rgb16 = RandomImage<RGB16>(19, 31, 2);
  ExpectSamePixels(rgb16.GetPointer(), RoundTrip(rgb16.GetPointer(), "oiio_rgb16.png").GetPointer(), "16-bit PNG");
  ExpectSamePixels(rgb16.GetPointer(), RoundTrip(rgb16.GetPointer(), "oiio_rgb16.tif").GetPointer(), "16-bit TIFF");
  auto gray16 = RandomImage<unsigned short>(40, 10, 3);
  ExpectSamePixels(gray16.GetPointer(), RoundTrip(gray16.GetPointer(), "oiio_gray16.tif").GetPointer(), "16-bit gray");
  auto rgbf = RandomImage<RGBF>(21, 17, 4);
  ExpectSamePixels(rgbf.GetPointer(), RoundTrip(rgbf.GetPointer(), "oiio_rgbf.exr").GetPointer(), "float RGB EXR");
  auto grayf = RandomImage<float>(13, 29, 5);
  ExpectSamePixels(grayf.GetPointer(), RoundTrip(grayf.GetPointer(), "oiio_grayf.exr").GetPointer(), "float EXR");
  // A reading that must differ: another seed (the comparison can fail).
  auto other = RandomImage<RGB8>(37, 23, 9);
  EXPECT_NE(std::memcmp(other->GetBufferPointer(), rgb8->GetBufferPointer(), 37 * 23 * 3), 0);
}

TEST(OpenImageIOImageIO, AlphaIsNeitherPremultipliedNorDivided)
{
  // RGBA with every alpha, including 0 and partial: OpenImageIO by default divides colors by alpha
  // on a PNG write and multiplies on read, which changes values; this IO stores them as given.
  using RGBA8 = itk::RGBAPixel<unsigned char>;
  using RGBA16 = itk::RGBAPixel<unsigned short>;
  auto rgba8 = RandomImage<RGBA8>(64, 16, 11);
  ExpectSamePixels(rgba8.GetPointer(), RoundTrip(rgba8.GetPointer(), "oiio_rgba8.png").GetPointer(), "8-bit RGBA PNG");
  ExpectSamePixels(rgba8.GetPointer(), RoundTrip(rgba8.GetPointer(), "oiio_rgba8.tif").GetPointer(), "8-bit RGBA TIFF");
  auto rgba16 = RandomImage<RGBA16>(16, 16, 12);
  ExpectSamePixels(rgba16.GetPointer(), RoundTrip(rgba16.GetPointer(), "oiio_rgba16.png").GetPointer(), "16-bit RGBA");
  // ITK's own PNG IO reads the same values from the file OpenImageIO wrote.
  auto reader = itk::ImageFileReader<itk::Image<RGBA8, 2>>::New();
  reader->SetFileName(ColorVolumeTest::OutputDir() + "/oiio_rgba8.png");
  reader->SetImageIO(itk::PNGImageIO::New());
  reader->Update();
  ExpectSamePixels(rgba8.GetPointer(), reader->GetOutput(), "OpenImageIO's RGBA PNG read by ITK's PNGImageIO");
  // Negative control: the alpha really is partial (a premultiplying IO would change these pixels).
  unsigned int partial = 0;
  const RGBA8 * p = rgba8->GetBufferPointer();
  for (unsigned int i = 0; i < 64 * 16; ++i)
  {
    partial += (p[i][3] != 0 && p[i][3] != 255 && p[i][0] > p[i][3]) ? 1 : 0;
  }
  EXPECT_GT(partial, 100u);
}

TEST(OpenImageIOImageIO, GeometryWhereTheFormatHasIt)
{
  auto image = RandomImage<float>(8, 6, 7);
  double spacing[2] = { 0.33, 0.5 };
  double origin[2] = { -12.5, 40.25 };
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  // OpenEXR keeps spacing and origin exactly (as float).
  auto exr = RoundTrip(image.GetPointer(), "oiio_geometry.exr");
  EXPECT_NEAR(exr->GetSpacing()[0], 0.33, 1e-6);
  EXPECT_NEAR(exr->GetSpacing()[1], 0.5, 1e-6);
  EXPECT_NEAR(exr->GetOrigin()[0], -12.5, 1e-6);
  EXPECT_NEAR(exr->GetOrigin()[1], 40.25, 1e-6);
  // TIFF keeps the spacing through its resolution.
  auto image16 = RandomImage<unsigned short>(8, 6, 8);
  image16->SetSpacing(spacing);
  auto tif = RoundTrip(image16.GetPointer(), "oiio_geometry.tif");
  EXPECT_NEAR(tif->GetSpacing()[0], 0.33, 1e-4);
  EXPECT_NEAR(tif->GetSpacing()[1], 0.5, 1e-4);
}

TEST(OpenImageIOImageIO, PalettePNGIsExpandedToRGB)
{
  COLORVOL_REQUIRE_DATA(path, "visible-woman/VisibleWomanEyeSlice.png");
  itk::OpenImageIOImageIOFactory::RegisterOneFactory(true);
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;
  auto reader = itk::ImageFileReader<RGBImage>::New();
  reader->SetFileName(path);
  reader->Update();
  EXPECT_STREQ(reader->GetImageIO()->GetNameOfClass(), "OpenImageIOImageIO");
  EXPECT_EQ(reader->GetImageIO()->GetNumberOfComponents(), 3u);
  const auto size = reader->GetOutput()->GetLargestPossibleRegion().GetSize();
  EXPECT_EQ(size[0], 127u);
  EXPECT_EQ(size[1], 162u);
  // A real color photograph: many pixels whose channels differ (not a gray index image).
  size_t colored = 0;
  const auto * p = reader->GetOutput()->GetBufferPointer();
  for (size_t i = 0; i < size[0] * size[1]; ++i)
  {
    colored += (std::abs(int(p[i][0]) - int(p[i][2])) > 20) ? 1 : 0;
  }
  EXPECT_GT(colored, size[0] * size[1] / 4);
}

TEST(OpenImageIOImageIO, FactoryServesFormatsITKLacks)
{
  itk::OpenImageIOImageIOFactory::RegisterOneFactory();
  itk::OpenImageIOImageIOFactory::RegisterOneFactory(); // registering twice is harmless
  size_t count = 0;
  for (auto * f : itk::ObjectFactoryBase::GetRegisteredFactories())
  {
    count += dynamic_cast<itk::OpenImageIOImageIOFactory *>(f) ? 1 : 0;
  }
  EXPECT_EQ(count, 1u);
  using ImageType = itk::Image<float, 2>;
  auto image = RandomImage<float>(5, 4, 11);
  const std::string path = ColorVolumeTest::OutputDir() + "/oiio_factory.exr";
  ColorVolumeTest::WriteImage(image.GetPointer(), path, false); // plain ImageFileWriter
  auto back = ColorVolumeTest::ReadImage<ImageType>(path);
  ExpectSamePixels(image.GetPointer(), back.GetPointer(), "EXR through the factory");
}

TEST(OpenImageIOImageIO, BadFilesThrowNamingTheFile)
{
  auto io = itk::OpenImageIOImageIO::New();
  EXPECT_FALSE(io->CanReadFile(""));
  EXPECT_FALSE(io->CanReadFile("/nonexistent/folder/image.png"));
  const std::string corrupt = ColorVolumeTest::OutputDir() + "/oiio_corrupt.png";
  {
    std::ofstream f(corrupt, std::ios::binary);
    f << "\x89PNG\r\n\x1a\n this is not a png at all";
  }
  EXPECT_FALSE(io->CanReadFile(corrupt.c_str()));
  io->SetFileName(corrupt);
  COLORVOL_EXPECT_ITK_EXCEPTION(io->ReadImageInformation(), "oiio_corrupt.png");
  // A volume cannot be written to a format of one image (PNG); it can to one of pages (EXR).
  auto volume = itk::Image<float, 3>::New();
  volume->SetRegions(itk::Size<3>{ { 2, 2, 2 } });
  volume->Allocate(true);
  auto writer = itk::ImageFileWriter<itk::Image<float, 3>>::New();
  writer->SetInput(volume);
  writer->SetFileName(ColorVolumeTest::OutputDir() + "/oiio_volume.png");
  writer->SetImageIO(itk::OpenImageIOImageIO::New());
  COLORVOL_EXPECT_ITK_EXCEPTION(writer->Update(), "cannot write a volume of 2 slices", "holds one image");
  writer->SetFileName(ColorVolumeTest::OutputDir() + "/oiio_volume.exr");
  EXPECT_NO_THROW(writer->Update());
}
