/*=========================================================================
 *
 *  Tests of ImageFileChecks: a bad file is one clear error naming it, before it is read.
 *
 *=========================================================================*/
#include "itkImageFileChecks.h"
#include "itkImageFileReader.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkQuietStandardError.h"
#include "itkRGBPixel.h"

#include "ColorVolumeTestHelpers.h"

#include <fstream>

#include <atomic>
#include <memory>
#include <thread>
#include <utility>
#include <vector>
#include <sys/stat.h>
#include <unistd.h>
namespace
{
void
WriteText(const std::string & path, const std::string & text)
{
  std::ofstream(path, std::ios::binary) << text;
}
} // namespace

TEST(ImageFileChecks, AGoodFileAndEmptyOrUnknownOnes)
{
  using Image = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  const auto image = ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 3>(
    { { 5, 4, 3 } }, [](const itk::Index<3> &) { return itk::RGBPixel<unsigned char>(static_cast<unsigned char>(7)); });
  ColorVolumeTest::WriteImage(image.GetPointer(), ColorVolumeTest::OutputFile("checks_good.mha"));
  const auto io = itk::ImageFileChecks::ReadHeader(ColorVolumeTest::OutputFile("checks_good.mha"));
  EXPECT_EQ(io->GetDimensions(2), 3u);
  EXPECT_EQ(io->GetNumberOfComponents(), 3u);
  WriteText(ColorVolumeTest::OutputFile("checks_empty.png"), "");
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(ColorVolumeTest::OutputFile("checks_empty.png")),
                                "checks_empty.png': the file is empty");
  WriteText(ColorVolumeTest::OutputFile("checks_text.png"), "not an image at all");
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(ColorVolumeTest::OutputFile("checks_text.png")),
                                "checks_text.png': not an image format ITK or OpenImageIO recognises");
  (void)Image::New();
}

TEST(ImageFileChecks, TruncatedMetaImagesAndOverflowingHeaders)
{
  // A raw MetaImage that promises 4 x 4 x 4 bytes and holds 10.
  WriteText(ColorVolumeTest::OutputFile("checks_short.raw"), std::string(10, 'x'));
  WriteText(
    ColorVolumeTest::OutputFile("checks_short.mhd"),
    "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\nElementDataFile = checks_short.raw\n");
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(ColorVolumeTest::OutputFile("checks_short.mhd")),
                                "truncated, 10 of 64 bytes");
  WriteText(ColorVolumeTest::OutputFile("checks_missing.mhd"),
            "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\nElementDataFile = nowhere.raw\n");
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(ColorVolumeTest::OutputFile("checks_missing.mhd")),
                                "its data file 'nowhere.raw' does not exist");
  WriteText(ColorVolumeTest::OutputFile("checks_huge.mha"),
            "ObjectType = Image\nNDims = 3\nDimSize = 4000000000 4000000000 4000000000\nElementType = "
            "MET_UCHAR\nElementDataFile = LOCAL\nx");
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(ColorVolumeTest::OutputFile("checks_huge.mha")),
                                "checks_huge.mha'");
}

TEST(ImageFileChecks, TheVoxelBudget)
{
  ::setenv("COLORVOL_MAX_VOXELS", "1000", 1);
  EXPECT_NO_THROW(itk::ImageFileChecks::CheckVoxelBudget(1000, "a volume"));
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::CheckVoxelBudget(1001, "a volume"),
                                "a volume has 1001 voxels, more than COLORVOL_MAX_VOXELS=1000");
  ::unsetenv("COLORVOL_MAX_VOXELS");
  EXPECT_NO_THROW(itk::ImageFileChecks::CheckVoxelBudget(1e12, "a volume"));
}

TEST(QuietStandardError, ScopesOfSeveralThreadsLeaveStandardErrorWhereItWas)
{
  // Two threads open and close quiet scopes in turn (as the slice-stack reader's slices do, each
  // probing its file's format), inside an enclosing scope and then outside any: standard error is
  // /dev/null while any scope lives and the original file again when the last one ends.
  const auto identity = [] {
    struct stat st;
    EXPECT_EQ(::fstat(STDERR_FILENO, &st), 0);
    return std::make_pair(st.st_dev, st.st_ino);
  };
  struct stat null;
  ASSERT_EQ(::stat("/dev/null", &null), 0);
  const auto original = identity();
  ASSERT_NE(original, std::make_pair(null.st_dev, null.st_ino)) << "the test's standard error is /dev/null already";
  for (bool enclosed : { true, false })
  {
    std::unique_ptr<itk::QuietStandardError> outer;
    if (enclosed)
    {
      outer = std::make_unique<itk::QuietStandardError>();
    }
    std::vector<std::thread> threads;
    std::atomic<int> quietInside{ 0 };
    for (int t = 0; t < 2; ++t)
    {
      threads.emplace_back([&] {
        for (int i = 0; i < 2000; ++i)
        {
          const itk::QuietStandardError quiet;
          struct stat st;
          quietInside += ::fstat(STDERR_FILENO, &st) == 0 && st.st_ino == null.st_ino && st.st_dev == null.st_dev;
        }
      });
    }
    for (auto & thread : threads)
    {
      thread.join();
    }
    EXPECT_EQ(quietInside.load(), 4000) << (enclosed ? "enclosed" : "alone");
    outer.reset();
    EXPECT_EQ(identity(), original) << (enclosed ? "enclosed" : "alone");
  }
}

TEST(ImageFileChecks, ReadsRegionsOfUncompressedMetaImagesAndRawNrrdsOnly)
{
  // An uncompressed .mha and .mhd, and a raw .nrrd (StreamingNrrdImageIO), can be read region by
  // region; the same compressed cannot (they are read whole). Then a region read through ITK's streaming reader holds
  // the same voxels as the whole file, and only that region is buffered.
  using Image3 = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  const auto image =
    ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 3>({ { 19, 13, 7 } }, [](const itk::Index<3> & i) {
      itk::RGBPixel<unsigned char> c;
      c[0] = static_cast<unsigned char>(i[0] * 13);
      c[1] = static_cast<unsigned char>(i[1] * 17);
      c[2] = static_cast<unsigned char>(i[2] * 31);
      return c;
    });
  const std::string dir = ColorVolumeTest::OutputDir() + "/";
  ColorVolumeTest::WriteImage(image.GetPointer(), dir + "regions_raw.mha", false);
  ColorVolumeTest::WriteImage(image.GetPointer(), dir + "regions_raw.mhd", false);
  ColorVolumeTest::WriteImage(image.GetPointer(), dir + "regions_zip.mha", true);
  ColorVolumeTest::WriteImage(image.GetPointer(), dir + "regions_raw.nrrd", false);
  ColorVolumeTest::WriteImage(image.GetPointer(), dir + "regions_zip.nrrd", true);
  EXPECT_TRUE(itk::ImageFileChecks::ReadsRegions(dir + "regions_raw.mha"));
  EXPECT_TRUE(itk::ImageFileChecks::ReadsRegions(dir + "regions_raw.mhd"));
  EXPECT_FALSE(itk::ImageFileChecks::ReadsRegions(dir + "regions_zip.mha"));
  EXPECT_TRUE(itk::ImageFileChecks::ReadsRegions(dir + "regions_raw.nrrd"));
  EXPECT_FALSE(itk::ImageFileChecks::ReadsRegions(dir + "regions_zip.nrrd"));
  EXPECT_FALSE(itk::ImageFileChecks::ReadsRegions(dir + "no_such_file.mha"));
  auto reader = itk::ImageFileReader<Image3>::New();
  reader->SetFileName(dir + "regions_raw.mha");
  reader->SetUseStreaming(true);
  reader->UpdateOutputInformation();
  itk::ImageRegion<3> region({ { 3, 2, 1 } }, { { 9, 5, 4 } });
  reader->GetOutput()->SetRequestedRegion(region);
  reader->Update();
  EXPECT_EQ(reader->GetOutput()->GetBufferedRegion(), region);
  size_t differ = 0;
  itk::ImageRegionConstIteratorWithIndex<Image3> it(reader->GetOutput(), region);
  for (; !it.IsAtEnd(); ++it)
  {
    differ += it.Get() != image->GetPixel(it.GetIndex());
  }
  EXPECT_EQ(differ, 0u);
}

TEST(ImageFileChecks, AMetaImageFileSeriesPatternHasOneIntegerConversion)
{
  // MetaIO formats an ElementDataFile series pattern with an int: %n (glibc aborts), %s or two
  // conversions are refused before it reads; one integer conversion passes the check.
  EXPECT_TRUE(itk::ImageFileChecks::IsOneIntegerConversion("slice%03d.raw"));
  EXPECT_TRUE(itk::ImageFileChecks::IsOneIntegerConversion("100%%_%d.raw"));
  EXPECT_TRUE(itk::ImageFileChecks::IsOneIntegerConversion("s%-2i"));
  for (const char * bad : { "slice%n.raw", "%s.raw", "%d_%d.raw", "no conversion.raw", "%999d.raw", "%.4d", "%" })
  {
    EXPECT_FALSE(itk::ImageFileChecks::IsOneIntegerConversion(bad)) << bad;
  }
  const std::string path = ColorVolumeTest::OutputFile("checks_pattern.mhd");
  WriteText(path,
            "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
            "ElementDataFile = checks_%n%d.raw 1 2 1\n");
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(path),
                                "checks_pattern.mhd",
                                "ElementDataFile 'checks_%n%d.raw 1 2 1' is not a printf pattern");
}

TEST(ImageFileChecks, AMetaImageHeaderLineMetaIOWouldOverflowIsRefused)
{
  // MetaIO 5.2 copies a header key into 255 bytes with strcpy (glibc's fortify aborts): such a
  // header is refused before MetaIO reads it; a key of 254 characters is not refused for its size.
  // Its keys are what it reads up to '=' or ':' after skipping white space, and a key that ends
  // without either makes it read on to the next separator, so that lines later the next key is
  // one a check by lines never saw (colorvolOptionsFuzzer's input): such a line is refused too.
  const std::string path = ColorVolumeTest::OutputFile("checks_key.mha");
  const auto header = [](const std::string & extra) {
    return "ObjectType = Image\nNDims = 3\n" + extra +
           "DimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + std::string(8, 'x');
  };
  const std::string longKey = std::string(272, 'K') + " = 1\n";
  WriteText(path, header(std::string(255, 'K') + " = 1\n"));
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(path),
                                "checks_key.mha",
                                "header line 3 has a key of 255 characters, more than MetaIO reads safely (254)");
  WriteText(path, header("  \t" + std::string(255, 'K') + ": 1\n"));
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(path), "checks_key.mha", "a key of 255 characters");
  WriteText(path, header("Comment = " + std::string(1000, 'c') + "\n"));
  COLORVOL_EXPECT_ITK_EXCEPTION(
    itk::ImageFileChecks::ReadHeader(path), "checks_key.mha", "header line 3 has more than 1000 characters");
  // The fuzzer's input: MetaIO takes "Modality" to the '=' of the next line, the next key is long.
  WriteText(path, header("Modality\nElementDataFile = LOCAL\n" + longKey));
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(path),
                                "checks_key.mha",
                                "header line 3 has a key without '=' (MetaIO would read the lines after it");
  WriteText(path, header("Modality\r= MET_MOD_OTHER\n"));
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(path), "checks_key.mha", "a key without '='");
  // What MetaIO stops at is a key ElementDataFile, after white space, not a line that starts so.
  WriteText(path, header("ElementDataFileX = 1\n" + longKey));
  COLORVOL_EXPECT_ITK_EXCEPTION(
    itk::ImageFileChecks::ReadHeader(path), "checks_key.mha", "header line 4 has a key of 272");
  // NDims beyond int: MetaIO's cast is undefined and its array reads loop for ever.
  for (const char * dims : { "22222222222222222222223", "0", "17", "-3", "nan", "x" })
  {
    WriteText(path,
              "ObjectType = Image\nNDims = " + std::string(dims) +
                "\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + std::string(8, 'x'));
    const std::string expected = "header line 2: NDims '" + std::string(dims) + "' is not a number of dimensions";
    COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(path), "checks_key.mha", expected.c_str());
  }
  // Good headers pass: a key of 254 characters, blank lines, CR LF line ends, ':' for '='.
  WriteText(path, header(std::string(254, 'K') + " = 1\n\n   \nModality : MET_MOD_OTHER\r\n"));
  EXPECT_NO_THROW(itk::ImageFileChecks::CheckMetaImageHeaderLines(path));
  EXPECT_NO_THROW(itk::ImageFileChecks::ReadHeader(path));
  // Nothing after the data file's line is a key (the pixels follow), however long.
  WriteText(path, header("") + longKey);
  EXPECT_NO_THROW(itk::ImageFileChecks::CheckMetaImageHeaderLines(path));
  // ':' separates ElementDataFile from its value too: the series checks see that value.
  const std::string series = ColorVolumeTest::OutputFile("checks_key.mhd");
  WriteText(series,
            "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
            "  ElementDataFile : checks_%n%d.raw 1 2 1\n");
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::ImageFileChecks::ReadHeader(series),
                                "checks_key.mhd",
                                "ElementDataFile 'checks_%n%d.raw 1 2 1' is not a printf pattern");
}

TEST(ImageFileChecks, AMetaImageFileSeriesIsOneMetaIOReadsSafely)
{
  // MetaIO 5.2 copies each word of a series pattern into 80 bytes unchecked and miscounts words
  // at doubled or trailing spaces (heap overflows: colorvolOptionsFuzzer found the first), loops
  // from min to max by step, and reads one slice per file into the image: every such pattern is
  // refused before it reads, naming the reason (min and max alone make MetaIO step by
  // (max - min) / slices, which always names a file too many); the usual forms pass (they fail
  // later, on the missing files, which is not this check's business).
  const std::string path = ColorVolumeTest::OutputFile("checks_series.mhd");
  const auto check = [&](const std::string & series) {
    WriteText(path,
              "ObjectType = Image\nNDims = 3\nDimSize = 2 2 4\nElementType = MET_UCHAR\nElementDataFile = " + series +
                "\n");
    itk::ImageFileChecks::CheckMetaImageComplete(path, nullptr);
  };
  for (const std::string good : { "s%03d.raw", "s%03d.raw 5", "s%03d.raw 1 4 1", "s%d.raw 2 8 2", "s%d.raw 1 4 1 2" })
  {
    EXPECT_NO_THROW(check(good)) << good;
  }
  const std::vector<std::pair<std::string, std::string>> bad = {
    { std::string(80, 'x') + "%d.raw 1 4 1", "words of 1 to 79 characters, one space apart" },
    { "s%d.raw  1 4 1", "words of 1 to 79 characters" },
    { "s%d.raw 1 4 1 ", "words of 1 to 79 characters" },
    { "s%d.raw 1 3", "steps by 0 from 1 to 3, which MetaIO never finishes" },
    { "s%d.raw 1 13", "names 5 files where the image is read from 4" }, // MetaIO's step: 12 / 4
    { "s%d.raw 1 4 0", "steps by 0 from 1 to 4" },
    { "s%d.raw 1 5 1", "names 5 files where the image is read from 4" },
    { "s%d.raw 4 1 1", "names 0 files" },
    { "s%d.raw 1 x 1", "has 'x' where MetaIO reads an integer" },
    { "s%d.raw 1 4 1 2 7", "has more than min, max, step and the file dimension" },
    { "s%d.raw 1 8 1 1", "names 8 files where the image is read from 4" },
  };
  for (const auto & [series, reason] : bad)
  {
    try
    {
      check(series);
      ADD_FAILURE() << "no exception for '" << series << "'";
    }
    catch (const itk::ExceptionObject & e)
    {
      EXPECT_NE(std::string(e.GetDescription()).find(reason), std::string::npos) << e.GetDescription();
    }
  }
}
