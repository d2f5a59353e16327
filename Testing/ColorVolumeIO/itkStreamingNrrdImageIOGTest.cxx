/*=========================================================================
 *
 *  Tests of StreamingNrrdImageIO: regions of raw NRRDs (attached, detached, big-endian) read
 *  without the rest, equal to ITK's NrrdImageIO reading the whole file; the NRRDs it must not
 *  stream (gzip, components not the fastest axis) still read whole.
 *
 *=========================================================================*/
#include "itkImageFileChecks.h"
#include "itkNrrdImageIO.h"
#include "itkRGBPixel.h"
#include "itkStreamingNrrdImageIO.h"

#include "ColorVolumeTestHelpers.h"

#include <fstream>

namespace
{
using RGB16 = itk::RGBPixel<unsigned short>;
using Volume16 = itk::Image<RGB16, 3>;

Volume16::Pointer
Pattern()
{
  return ColorVolumeTest::MakeImage<RGB16, 3>(itk::Size<3>{ { 13, 9, 7 } }, [](const itk::Index<3> & i) {
    RGB16 p;
    for (unsigned int c = 0; c < 3; ++c)
    {
      p[c] = static_cast<unsigned short>((i[0] * 7919 + i[1] * 104729 + i[2] * 1299709 + c * 4099) % 65536);
    }
    return p;
  });
}

/** \a path read through \a io (whole, or \a region streamed). */
Volume16::Pointer
Read(const std::string & path, itk::ImageIOBase * io, const Volume16::RegionType * region = nullptr)
{
  auto reader = itk::ImageFileReader<Volume16>::New();
  reader->SetFileName(path);
  reader->SetImageIO(io);
  if (region)
  {
    reader->SetUseStreaming(true);
    reader->GetOutput()->SetRequestedRegion(*region);
  }
  reader->Update();
  return reader->GetOutput();
}

unsigned int
Differences(const Volume16 * a, const Volume16 * whole, const Volume16::RegionType & region)
{
  unsigned int differ = 0;
  itk::ImageRegionConstIteratorWithIndex<Volume16> it(a, region);
  for (; !it.IsAtEnd(); ++it)
  {
    differ += it.Get() != whole->GetPixel(it.GetIndex()) ? 1 : 0;
  }
  return differ;
}
} // namespace

TEST(StreamingNrrdImageIO, RegionsOfRawNrrdsAreReadAlone)
{
  const auto image = Pattern();
  const Volume16::RegionType region({ { 2, 3, 1 } }, { { 8, 4, 3 } });
  for (const std::string name : { "nrrd_raw.nrrd", "nrrd_raw.nhdr" })
  {
    const std::string path = ColorVolumeTest::OutputFile(name);
    ColorVolumeTest::WriteImage(image.GetPointer(), path, false);
    EXPECT_TRUE(itk::ImageFileChecks::ReadsRegions(path)) << name;
    const auto io = itk::ImageFileChecks::CreateReadIO(path);
    EXPECT_STREQ(io->GetNameOfClass(), "StreamingNrrdImageIO");
    const auto part = Read(path, io, &region);
    EXPECT_EQ(part->GetBufferedRegion(), region) << name << ": only the region was read";
    const auto whole = Read(path, itk::NrrdImageIO::New());
    EXPECT_EQ(Differences(part, whole, region), 0u) << name;
    EXPECT_EQ(Differences(whole, image, image->GetLargestPossibleRegion()), 0u) << name;
  }
  // Negative control: a region of another volume differs.
  ColorVolumeTest::WriteImage(image.GetPointer(), ColorVolumeTest::OutputFile("nrrd_raw.nrrd"), false);
  auto other = Pattern();
  other->GetBufferPointer()[2 + 3 * 13 + 1 * 13 * 9][1] ^= 1;
  const auto part = Read(ColorVolumeTest::OutputFile("nrrd_raw.nrrd"),
                         itk::ImageFileChecks::CreateReadIO(ColorVolumeTest::OutputFile("nrrd_raw.nrrd")),
                         &region);
  EXPECT_EQ(Differences(part, other, region), 1u);
}

TEST(StreamingNrrdImageIO, BigEndianDataIsSwapped)
{
  // A hand-written big-endian NRRD of 16-bit RGB, streamed, equals the pattern.
  const auto image = Pattern();
  const std::string path = ColorVolumeTest::OutputFile("nrrd_big.nrrd");
  {
    std::ofstream f(path, std::ios::binary);
    f << "NRRD0004\n# big-endian\ntype: unsigned short\ndimension: 4\nsizes: 3 13 9 7\n"
      << "kinds: RGB-color domain domain domain\nendian: big\nencoding: raw\n\n";
    const size_t n = image->GetBufferedRegion().GetNumberOfPixels() * 3;
    const auto * v = reinterpret_cast<const unsigned short *>(image->GetBufferPointer());
    for (size_t i = 0; i < n; ++i)
    {
      const char bytes[2] = { static_cast<char>(v[i] >> 8), static_cast<char>(v[i] & 0xff) };
      f.write(bytes, 2);
    }
  }
  const Volume16::RegionType region({ { 5, 0, 2 } }, { { 8, 9, 5 } });
  auto io = itk::StreamingNrrdImageIO::New();
  const auto part = Read(path, io, &region);
  EXPECT_TRUE(io->CanStreamRead());
  EXPECT_EQ(part->GetBufferedRegion(), region);
  EXPECT_EQ(Differences(part, image, region), 0u);
  EXPECT_EQ(Differences(Read(path, itk::NrrdImageIO::New()), image, image->GetLargestPossibleRegion()), 0u)
    << "ITK's own reader agrees";
}

TEST(StreamingNrrdImageIO, OtherNrrdsAreReadWhole)
{
  const auto image = Pattern();
  const Volume16::RegionType region({ { 1, 1, 1 } }, { { 4, 4, 4 } });
  // gzip: read whole through NrrdImageIO.
  const std::string gzip = ColorVolumeTest::OutputFile("nrrd_gzip.nrrd");
  ColorVolumeTest::WriteImage(image.GetPointer(), gzip, true);
  EXPECT_FALSE(itk::ImageFileChecks::ReadsRegions(gzip));
  auto io = itk::StreamingNrrdImageIO::New();
  const auto part = Read(gzip, io, &region);
  EXPECT_FALSE(io->CanStreamRead());
  EXPECT_EQ(part->GetBufferedRegion(), image->GetLargestPossibleRegion()) << "read whole";
  EXPECT_EQ(Differences(part, image, region), 0u);
  // Components along the slowest axis (sizes 13 9 7 3): not streamed, still read correctly.
  const std::string last = ColorVolumeTest::OutputFile("nrrd_last.nrrd");
  {
    std::ofstream f(last, std::ios::binary);
    f << "NRRD0004\ntype: unsigned short\ndimension: 4\nsizes: 13 9 7 3\n"
      << "kinds: domain domain domain RGB-color\nendian: little\nencoding: raw\n\n";
    for (unsigned int c = 0; c < 3; ++c)
    {
      for (size_t i = 0; i < image->GetBufferedRegion().GetNumberOfPixels(); ++i)
      {
        const unsigned short v = image->GetBufferPointer()[i][c];
        f.write(reinterpret_cast<const char *>(&v), 2);
      }
    }
  }
  EXPECT_FALSE(itk::ImageFileChecks::ReadsRegions(last)) << "StreamingNrrdImageIO::IsStreamable checks the layout";
  auto lastIO = itk::StreamingNrrdImageIO::New();
  const auto read = Read(last, lastIO, &region);
  EXPECT_FALSE(lastIO->CanStreamRead());
  EXPECT_EQ(Differences(read, image, image->GetLargestPossibleRegion()), 0u);
}
