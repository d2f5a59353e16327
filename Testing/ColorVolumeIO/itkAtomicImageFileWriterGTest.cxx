/*=========================================================================
 *
 *  Tests of AtomicImageFileWriter: the file appears complete or not at all, and a failed write
 *  leaves the previous file and no temporary file.
 *
 *=========================================================================*/
#include "itkAtomicImageFileWriter.h"
#include "itkRGBAPixel.h"

#include "ColorVolumeTestHelpers.h"

#include <fstream>
#include <sstream>

namespace
{
using RGBA = itk::RGBAPixel<unsigned char>;
using Image2 = itk::Image<RGBA, 2>;

std::string
Bytes(const std::string & path)
{
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Image2::Pointer
Picture(unsigned char value)
{
  return ColorVolumeTest::MakeImage<RGBA, 2>({ { 7, 5 } }, [value](const itk::Index<2> & i) {
    RGBA p;
    p[0] = static_cast<unsigned char>(value + i[0]);
    p[1] = static_cast<unsigned char>(i[1] * 30);
    p[2] = value;
    p[3] = 200;
    return p;
  });
}
} // namespace

TEST(AtomicImageFileWriter, WritesAndReadsBackEveryLosslessFormat)
{
  for (const char * ext : { ".png", ".mha", ".tif", ".nrrd" })
  {
    const std::string path = ColorVolumeTest::OutputFile(std::string("atomic_picture") + ext);
    itk::WriteImageFileAtomically(Picture(40).GetPointer(), path);
    EXPECT_TRUE(
      ColorVolumeTest::BitIdentical(ColorVolumeTest::ReadImage<Image2>(path).GetPointer(), Picture(40).GetPointer()))
      << ext;
    EXPECT_FALSE(ColorVolumeTest::FileExists(itk::AtomicWriteDetail::TemporaryName(path))) << ext;
  }
  auto writer = itk::AtomicImageFileWriter<Image2>::New();
  EXPECT_STREQ(writer->GetNameOfClass(), "AtomicImageFileWriter");
}

TEST(AtomicImageFileWriter, AFailedWriteLeavesThePreviousFile)
{
  const std::string path = ColorVolumeTest::OutputFile("atomic_keep.png");
  itk::WriteImageFileAtomically(Picture(10).GetPointer(), path);
  const std::string before = Bytes(path);
  // A 3-D image under a PNG name is refused before anything is written.
  using Volume = itk::Image<RGBA, 3>;
  const auto volume =
    ColorVolumeTest::MakeImage<RGBA, 3>({ { 2, 2, 2 } }, [](const itk::Index<3> &) { return RGBA(); });
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::WriteImageFileAtomically(volume.GetPointer(), path),
                                "atomic_keep.png': PNG holds 2-D images and this is a 3-D volume");
  // A folder that does not exist: the write fails, nothing appears.
  COLORVOL_EXPECT_ITK_EXCEPTION(
    itk::WriteImageFileAtomically(Picture(20).GetPointer(), ColorVolumeTest::OutputFile("no_such_folder/x.png")),
    "x.png");
  EXPECT_EQ(Bytes(path), before);
  EXPECT_FALSE(ColorVolumeTest::FileExists(itk::AtomicWriteDetail::TemporaryName(path)));
  (void)Volume::New();
}

TEST(AtomicImageFileWriter, TextFiles)
{
  itk::WriteTextFileAtomically("one\ntwo\n", ColorVolumeTest::OutputFile("atomic_text.csv"));
  EXPECT_EQ(Bytes(ColorVolumeTest::OutputFile("atomic_text.csv")), "one\ntwo\n");
  COLORVOL_EXPECT_ITK_EXCEPTION(itk::WriteTextFileAtomically("x", ColorVolumeTest::OutputFile("no_such_folder/t.csv")),
                                "cannot write");
}
