/*=========================================================================
 *
 *  Tests of SliceStackFileNames: folders, globs and printf patterns, in numeric order, within a
 *  slice range, and patterns that are refused.
 *
 *=========================================================================*/
#include "itkSliceStackFileNames.h"

#include "ColorVolumeTestHelpers.h"

#include <fstream>

namespace
{
/** A fresh folder under the test output folder holding empty files named \a names. */
std::string
Folder(const std::string & name, const std::vector<std::string> & names)
{
  const std::string dir = ColorVolumeTest::OutputDir() + "/" + name;
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  for (const auto & n : names)
  {
    std::ofstream(dir + "/" + n) << "x";
  }
  return dir;
}

std::vector<std::string>
Names(const std::string & pattern)
{
  auto names = itk::SliceStackFileNames::New();
  names->SetPattern(pattern);
  return names->GetFileNames();
}
} // namespace

TEST(SliceStackFileNames, AFolderInNumericOrderWithImageExtensionsOnly)
{
  const std::string dir = Folder("names_folder", { "a10.png", "a9.PNG", "a100.jpg", "notes.txt", "a11.tif", "b9.png" });
  const std::vector<std::string> expected = {
    dir + "/a9.PNG", dir + "/b9.png", dir + "/a10.png", dir + "/a11.tif", dir + "/a100.jpg"
  };
  EXPECT_EQ(Names(dir), expected);
  EXPECT_TRUE(itk::SliceStackFileNames::IsStack(dir));
  EXPECT_FALSE(itk::SliceStackFileNames::IsStack(dir + "/a10.png"));
  EXPECT_EQ(itk::SliceStackFileNames::SliceNumber("vm1300_x2.png"), 2);
  EXPECT_EQ(itk::SliceStackFileNames::SliceNumber("dir9/slice.png"), -1);
}

TEST(SliceStackFileNames, GlobPatternAndSliceRange)
{
  const std::string dir = Folder("names_glob", { "s5.png", "s10.png", "s15.png", "s20.png", "t10.png" });
  EXPECT_EQ(Names(dir + "/s*.png"),
            (std::vector<std::string>{ dir + "/s5.png", dir + "/s10.png", dir + "/s15.png", dir + "/s20.png" }));
  auto names = itk::SliceStackFileNames::New();
  names->SetPattern(dir + "/s%d.png");
  EXPECT_EQ(names->GetFileNames().size(), 4u);
  names->SetSliceRange(10, 15);
  EXPECT_EQ(names->GetFileNames(), (std::vector<std::string>{ dir + "/s10.png", dir + "/s15.png" }));
  names->SetPattern(dir + "/s%03d.png"); // names s010.png ...: none exist
  EXPECT_TRUE(names->GetFileNames().empty());
  names->SetPattern(dir + "/nomatch*.png");
  EXPECT_TRUE(names->GetFileNames().empty());
}

TEST(SliceStackFileNames, APrintfPatternNeedsOneIntegerConversion)
{
  const std::string dir = Folder("names_pattern", { "100%_7.png" });
  auto names = itk::SliceStackFileNames::New();
  names->SetPattern(dir + "/100%%_%d.png");
  EXPECT_EQ(names->GetFileNames(), (std::vector<std::string>{ dir + "/100%_7.png" }));
  for (const char * bad : { "/x%s.png", "/x%d%d.png", "/x%n.png", "/x%.png" })
  {
    names->SetPattern(dir + bad);
    COLORVOL_EXPECT_ITK_EXCEPTION(names->GetFileNames(), "SliceStackFileNames", "integer conversion");
  }
}
