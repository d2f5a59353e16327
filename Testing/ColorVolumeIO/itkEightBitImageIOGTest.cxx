/*=========================================================================
 *
 *  Tests of EightBitImageIO (16-bit and float files into 8-bit images, scaled, not cast) and of
 *  OpenImageIOImageIO's multi-page volumes (written and read back by OpenImageIO and by ITK's own
 *  TIFF reader).
 *
 *=========================================================================*/
#include "itkEightBitImageIO.h"
#include "itkImageFileChecks.h"
#include "itkMetaImageIO.h"
#include "itkOpenImageIOImageIO.h"
#include "itkRGBPixel.h"
#include "itkTIFFImageIO.h"

#include "ColorVolumeTestHelpers.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <limits>

namespace
{
using RGB8 = itk::RGBPixel<unsigned char>;
using RGB16 = itk::RGBPixel<unsigned short>;
using RGBF = itk::RGBPixel<float>;
using RGB8Volume = itk::Image<RGB8, 3>;

/** \a path read into 8-bit RGB through EightBitImageIO (with \a region, streamed). */
RGB8Volume::Pointer
ReadEightBit(const std::string & path,
             const RGB8Volume::RegionType * region = nullptr,
             itk::EightBitImageIO ** ioOut = nullptr)
{
  auto reader = itk::ImageFileReader<RGB8Volume>::New();
  reader->SetFileName(path);
  auto io = itk::ImageFileChecks::CreateEightBitReadIO(path);
  reader->SetImageIO(io);
  if (region)
  {
    reader->SetUseStreaming(true);
    reader->GetOutput()->SetRequestedRegion(*region);
  }
  reader->Update();
  if (ioOut)
  {
    *ioOut = static_cast<itk::EightBitImageIO *>(io.GetPointer());
    (*ioOut)->Register();
  }
  return reader->GetOutput();
}
} // namespace

TEST(EightBitImageIO, ScalesSixteenBitComponentsToTheNearestEightBitValue)
{
  // Every 16-bit value: round(v * 255 / 65535), computed in double here; the boundaries 32767 ->
  // 127 and 32768 -> 128 and the extremes 0 and 65535 are among them. ITK's own cast (the low byte)
  // is the negative control.
  const unsigned int n = 65536 / 3 + 1;
  const auto image = ColorVolumeTest::MakeImage<RGB16, 3>(itk::Size<3>{ { n, 1, 1 } }, [](const itk::Index<3> & i) {
    RGB16 p;
    for (unsigned int c = 0; c < 3; ++c)
    {
      p[c] = static_cast<unsigned short>(std::min<long>(65535, 3 * i[0] + c));
    }
    return p;
  });
  const std::string path = ColorVolumeTest::OutputFile("eightbit_all16.mha");
  ColorVolumeTest::WriteImage(image.GetPointer(), path);
  const auto read = ReadEightBit(path);
  unsigned int wrong = 0;
  for (unsigned int x = 0; x < n; ++x)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      const unsigned int v = image->GetPixel({ { x, 0, 0 } })[c];
      const auto expected = static_cast<unsigned char>(std::lround(v * 255.0 / 65535.0));
      wrong += read->GetPixel({ { x, 0, 0 } })[c] != expected ? 1 : 0;
    }
  }
  EXPECT_EQ(wrong, 0u);
  // Voxel 10922 holds 32766, 32767 and 32768.
  EXPECT_EQ(read->GetPixel({ { 10922, 0, 0 } })[1], 127) << "32767";
  EXPECT_EQ(read->GetPixel({ { 10922, 0, 0 } })[2], 128) << "32768";
  EXPECT_EQ(read->GetPixel({ { n - 1, 0, 0 } })[2], 255) << "65535";
  EXPECT_EQ(read->GetPixel({ { 0, 0, 0 } })[0], 0) << "0";
  const auto cast = ColorVolumeTest::ReadImage<RGB8Volume>(path);
  EXPECT_NE(cast->GetPixel({ { 10922, 0, 0 } })[2], read->GetPixel({ { 10922, 0, 0 } })[2]) << "the cast differs";
}

TEST(EightBitImageIO, ClampsRealComponentsAndReadsNonFiniteOnesAsZeroOrFull)
{
  const float inf = std::numeric_limits<float>::infinity();
  const float values[] = { -1.0f,  0.0f, 0.5f / 255.0f, 1.5f / 255.0f, 0.5f,
                           1.0f,   2.0f, inf,           -inf,          std::numeric_limits<float>::quiet_NaN(),
                           1e-30f, 0.99f };
  const unsigned char expected[] = { 0, 0, 1, 2, 128, 255, 255, 255, 0, 0, 0, 252 };
  const unsigned int n = sizeof(values) / sizeof(values[0]);
  const auto image = ColorVolumeTest::MakeImage<RGBF, 3>(itk::Size<3>{ { n, 2, 1 } },
                                                         [&](const itk::Index<3> & i) { return RGBF(values[i[0]]); });
  const std::string path = ColorVolumeTest::OutputFile("eightbit_float.mha");
  ColorVolumeTest::WriteImage(image.GetPointer(), path);
  itk::EightBitImageIO * io = nullptr;
  const auto read = ReadEightBit(path, nullptr, &io);
  for (unsigned int x = 0; x < n; ++x)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      EXPECT_EQ(read->GetPixel({ { x, 1, 0 } })[c], expected[x]) << "value " << values[x];
    }
  }
  EXPECT_EQ(io->GetNumberOfNonFiniteComponents(), 3u * 3u * 2u) << "inf, -inf and NaN in 3 channels, 2 rows";
  EXPECT_FALSE(io->GetEncodesLinearLight()) << "MetaImage declares no color space";
  io->UnRegister();
}

TEST(EightBitImageIO, EncodesLinearLightWithTheSRGBCurve)
{
  // OpenEXR declares linear light: v is sRGB-encoded (IEC 61966-2-1) before rounding.
  const float values[] = { 0.0f, 0.001f, 0.0031308f, 0.18f, 0.5f, 1.0f, 4.0f };
  const unsigned int n = sizeof(values) / sizeof(values[0]);
  std::vector<float> pixels;
  for (float v : values)
  {
    pixels.insert(pixels.end(), { v, v, v });
  }
  const std::string path = ColorVolumeTest::OutputFile("eightbit_linear.exr");
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path, OIIO::ImageSpec(int(n), 1, 3, OIIO::TypeDesc::FLOAT)) &&
              out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()) && out->close());
  itk::OpenImageIOImageIOFactory::RegisterOneFactory();
  auto reader = itk::ImageFileReader<itk::Image<RGB8, 2>>::New();
  reader->SetFileName(path);
  auto io = itk::ImageFileChecks::CreateEightBitReadIO(path);
  reader->SetImageIO(io);
  reader->Update();
  EXPECT_TRUE(static_cast<itk::EightBitImageIO *>(io.GetPointer())->GetEncodesLinearLight());
  for (unsigned int x = 0; x < n; ++x)
  {
    const double v = std::min(1.0, double(values[x]));
    const double encoded = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
    EXPECT_EQ(reader->GetOutput()->GetPixel({ { x, 0 } })[0], std::lround(255.0 * encoded)) << values[x];
  }
  EXPECT_EQ(reader->GetOutput()->GetPixel({ { 4, 0 } })[0], 188) << "linear 0.5 is sRGB 188, not 128";
}

TEST(EightBitImageIO, StreamedRegionsEqualTheWholeRead)
{
  // An uncompressed 16-bit MetaImage streams: a region read through the IO equals that region of
  // the whole read.
  const auto image = ColorVolumeTest::MakeImage<RGB16, 3>(itk::Size<3>{ { 20, 15, 10 } }, [](const itk::Index<3> & i) {
    RGB16 p;
    for (unsigned int c = 0; c < 3; ++c)
    {
      p[c] = static_cast<unsigned short>((i[0] * 7919 + i[1] * 104729 + i[2] * 1299709 + c * 31) % 65536);
    }
    return p;
  });
  const std::string path = ColorVolumeTest::OutputFile("eightbit_stream.mha");
  ColorVolumeTest::WriteImage(image.GetPointer(), path, false);
  const auto whole = ReadEightBit(path);
  const RGB8Volume::RegionType region({ { 3, 4, 5 } }, { { 9, 6, 4 } });
  const auto part = ReadEightBit(path, &region);
  ASSERT_TRUE(part->GetBufferedRegion().IsInside(region));
  EXPECT_LT(part->GetBufferedRegion().GetNumberOfPixels(), whole->GetBufferedRegion().GetNumberOfPixels())
    << "only part of the file was read";
  unsigned int differ = 0;
  itk::ImageRegionConstIteratorWithIndex<RGB8Volume> it(part, region);
  for (; !it.IsAtEnd(); ++it)
  {
    differ += it.Get() != whole->GetPixel(it.GetIndex()) ? 1 : 0;
  }
  EXPECT_EQ(differ, 0u);
}

TEST(OpenImageIOImageIO, MultiPageTIFFIsAVolume)
{
  // A 3-D 16-bit RGB volume written through OpenImageIOImageIO is a TIFF of 5 pages: OpenImageIO's
  // own reader sees 5 subimages, ITK's TIFF reader reads the same voxels, and reading it back
  // through the IO (the tool's path: ImageFileChecks::CreateReadIO) gives them again.
  using Volume16 = itk::Image<RGB16, 3>;
  const auto image = ColorVolumeTest::MakeImage<RGB16, 3>(itk::Size<3>{ { 11, 7, 5 } }, [](const itk::Index<3> & i) {
    RGB16 p;
    for (unsigned int c = 0; c < 3; ++c)
    {
      p[c] = static_cast<unsigned short>(i[0] * 5000 + i[1] * 300 + i[2] * 11 + c);
    }
    return p;
  });
  const std::string path = ColorVolumeTest::OutputFile("oiio_pages.tif");
  auto writer = itk::ImageFileWriter<Volume16>::New();
  writer->SetInput(image);
  writer->SetFileName(path);
  writer->SetImageIO(itk::OpenImageIOImageIO::New());
  writer->Update();
  auto in = OIIO::ImageInput::open(path);
  ASSERT_TRUE(in);
  int pages = 1;
  while (in->seek_subimage(pages, 0))
  {
    ++pages;
  }
  EXPECT_EQ(pages, 5);
  in->close();
  const auto io = itk::ImageFileChecks::CreateReadIO(path);
  EXPECT_STREQ(io->GetNameOfClass(), "OpenImageIOImageIO");
  auto reader = itk::ImageFileReader<Volume16>::New();
  reader->SetFileName(path);
  reader->SetImageIO(io);
  reader->Update();
  auto itkReader = itk::ImageFileReader<Volume16>::New();
  itkReader->SetFileName(path);
  itkReader->SetImageIO(itk::TIFFImageIO::New());
  itkReader->Update();
  for (const Volume16 * read : { reader->GetOutput(), itkReader->GetOutput() })
  {
    ASSERT_EQ(read->GetLargestPossibleRegion().GetSize(), image->GetLargestPossibleRegion().GetSize());
    EXPECT_EQ(std::memcmp(read->GetBufferPointer(), image->GetBufferPointer(), 11 * 7 * 5 * sizeof(RGB16)), 0);
  }
  // Negative control: the last page alone differs from the first.
  EXPECT_NE(reader->GetOutput()->GetPixel({ { 3, 3, 4 } }), reader->GetOutput()->GetPixel({ { 3, 3, 0 } }));
}

TEST(OpenImageIOImageIO, PagesOfDifferentSizesAreRefusedNamingThePage)
{
  const std::string path = ColorVolumeTest::OutputFile("oiio_pages_bad.tif");
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  const OIIO::ImageSpec specs[2] = { OIIO::ImageSpec(8, 8, 3, OIIO::TypeDesc::UINT8),
                                     OIIO::ImageSpec(4, 8, 3, OIIO::TypeDesc::UINT8) };
  std::vector<unsigned char> pixels(8 * 8 * 3, 100);
  ASSERT_TRUE(out->open(path, 2, specs));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  ASSERT_TRUE(out->open(path, specs[1], OIIO::ImageOutput::AppendSubimage));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  ASSERT_TRUE(out->close());
  auto reader = itk::ImageFileReader<itk::Image<RGB8, 3>>::New();
  reader->SetFileName(path);
  reader->SetImageIO(itk::OpenImageIOImageIO::New());
  COLORVOL_EXPECT_ITK_EXCEPTION(reader->Update(), "page 1 is 4x8");
}
