/*=========================================================================
 *
 *  Tests of the colorvol command-line tool: each subcommand's happy path on small inputs, slice
 *  stacks from a folder, a glob and a printf pattern, and the bad inputs with their exit codes and
 *  one-line messages (nothing written on failure).
 *
 *=========================================================================*/
#include "itkAtomicImageFileWriter.h"
#include "itkRGBAPixel.h"
#include "itkRGBPixel.h"

#include "ColorVolumeTestHelpers.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <limits>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <utility>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

namespace
{
struct Result
{
  int code{ -1 };
  std::string out, err;
};

std::string
Slurp(const std::string & path)
{
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/** Runs colorvol with \a args (a shell-quoted string) in the test output folder. Its stdout and
 * stderr go to files named after the running test, so that CTest may run the tests in parallel. */
Result
RunColorvol(const std::string & args, const std::string & shellPrefix = "")
{
  static int counter = 0;
  const auto * info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string tag = std::string(info ? info->name() : "global") + "_" + std::to_string(counter++);
  std::replace(tag.begin(), tag.end(), '/', '_');
  const std::string dir = ColorVolumeTest::OutputDir();
  // A hang fails the test (timeout's exit 124) instead of stalling the suite.
  const std::string cmd = "cd '" + dir + "' && " + shellPrefix + " timeout -k 5 120 '" + COLORVOL_CLI + "' " + args +
                          " > cli_" + tag + ".out 2> cli_" + tag + ".err";
  const int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = Slurp(dir + "/cli_" + tag + ".out");
  r.err = Slurp(dir + "/cli_" + tag + ".err");
  return r;
}

std::string
Out(const std::string & name)
{
  return ColorVolumeTest::OutputDir() + "/" + name;
}

void
ExpectFailure(const std::string & args,
              int code,
              const std::string & message,
              const std::string & noFile = "",
              const std::string & shellPrefix = "")
{
  if (!noFile.empty())
  {
    std::remove(Out(noFile).c_str());
  }
  const Result r = RunColorvol(args, shellPrefix);
  EXPECT_EQ(r.code, code) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << args << ": stderr was '" << r.err << "'";
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  if (!noFile.empty())
  {
    EXPECT_FALSE(ColorVolumeTest::FileExists(Out(noFile))) << noFile << " written despite the failure";
  }
}

/** A small phantom volume (written once) for the commands to read. */
const std::string &
PhantomFile()
{
  // One per test process (CTest runs each test in its own process, possibly in parallel).
  static const std::string path = [] {
    std::string name = std::string("cli_phantom_") + ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(name.begin(), name.end(), '/', '_');
    const Result r =
      RunColorvol("phantom -o " + name + ".mha --labels " + name + "_labels.mha --size 48,40,12 --spacing 1,1,2");
    EXPECT_EQ(r.code, 0) << r.err;
    return Out(name + ".mha");
  }();
  return path;
}
} // namespace

TEST(colorvol, HelpAndUsage)
{
  EXPECT_EQ(RunColorvol("--help").code, 0);
  EXPECT_NE(RunColorvol("--help").out.find("render IN -o OUT.png"), std::string::npos);
  for (const char * cmd : { "render", "opacity", "phantom", "figures", "rank-tf", "compare" })
  {
    const Result r = RunColorvol(std::string(cmd) + " --help");
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_NE(r.out.find("usage: colorvol " + std::string(cmd)), std::string::npos) << r.out;
  }
  EXPECT_NE(RunColorvol("render --help").out.find("--tf NAME"), std::string::npos);
  ExpectFailure("", 2, "no command");
  ExpectFailure("frobnicate", 2, "unknown command 'frobnicate'");
}

TEST(colorvol, CompareChannelByChannel)
{
  // Pure blue and a red of the same luminance (0.0722 x 255 = 0.2126 x 87), an 8 x 6 image each,
  // and the blue with one pixel 3 codes off in green.
  using RGB = itk::RGBPixel<unsigned char>;
  const auto write = [](const std::string & name, unsigned char r, unsigned char b, bool onePixelOff) {
    auto image = itk::Image<RGB, 2>::New();
    image->SetRegions(itk::Size<2>{ { 8, 6 } });
    image->Allocate();
    RGB c;
    c[0] = r;
    c[1] = 0;
    c[2] = b;
    image->FillBuffer(c);
    if (onePixelOff)
    {
      c[1] = 3;
      image->SetPixel({ { 5, 2 } }, c);
    }
    ColorVolumeTest::WriteImage(image.GetPointer(), Out(name));
  };
  write("cmp_blue.png", 0, 255, false);
  write("cmp_red.png", 87, 0, false);
  write("cmp_blue_off.png", 0, 255, true);

  Result r = RunColorvol("compare cmp_blue.png cmp_blue.png");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("equal within 0 ", 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("0 of 48 pixels beyond the tolerance"), std::string::npos) << r.out;

  r = RunColorvol("compare cmp_blue.png cmp_red.png --tolerance 0.0079");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.out.rfind("differ within 0.0079 ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("R 0.341176 (87 codes), G 0 (0 codes), B 1 (255 codes); 48 of 48 pixels"), std::string::npos)
    << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;

  // One pixel 3 codes off: beyond 2 codes, within 3; the difference image shows where (x 8).
  std::remove(Out("cmp_diff.png").c_str());
  r = RunColorvol("compare cmp_blue.png cmp_blue_off.png --tolerance 0.0079 --diff cmp_diff.png");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("1 of 48 pixels beyond the tolerance"), std::string::npos) << r.out;
  const auto diff = ColorVolumeTest::ReadImage<itk::Image<RGB, 2>>(Out("cmp_diff.png"));
  EXPECT_EQ(int(diff->GetPixel({ { 5, 2 } })[1]), 24);
  EXPECT_EQ(int(diff->GetPixel({ { 4, 2 } })[1]), 0);
  EXPECT_EQ(RunColorvol("compare cmp_blue.png cmp_blue_off.png --tolerance 0.0118").code, 0);

  // Files that cannot be compared and bad usage: exit 2 (as cmp and diff), one line.
  ExpectFailure("compare cmp_blue.png cmp_none.png", 2, "cannot read '");
  ExpectFailure("compare cmp_blue.png", 2, "expects two images A B, got 1");
  ExpectFailure("compare cmp_blue.png cmp_red.png --tolerance -1", 2, "--tolerance expects a number >= 0, got '-1'");
  ExpectFailure("compare cmp_blue.png cmp_red.png --tolerance nan", 2, "--tolerance");
  ExpectFailure("compare cmp_blue.png cmp_red.png --diff /nonexistent/d.png", 2, "output folder '/nonexistent'");
  ExpectFailure("compare cmp_blue.png cmp_red.png --diff cmp_red.png", 2, "is the input; refusing to overwrite it");
}

TEST(colorvol, PhantomWritesVolumeAndLabels)
{
  PhantomFile();
  auto image = ColorVolumeTest::ReadImage<itk::Image<itk::RGBPixel<unsigned char>, 3>>(PhantomFile());
  EXPECT_EQ(image->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 48, 40, 12 } }));
  EXPECT_DOUBLE_EQ(image->GetSpacing()[2], 2.0);
  auto labels = ColorVolumeTest::ReadImage<itk::Image<unsigned char, 3>>(
    PhantomFile().substr(0, PhantomFile().size() - 4) + "_labels.mha");
  EXPECT_EQ(labels->GetPixel({ { 0, 0, 0 } }), 0); // embedding medium
}

TEST(colorvol, RenderEveryTransferFunction)
{
  const std::string in = PhantomFile();
  for (const char * tf : { "L",
                           "u",
                           "v",
                           "rgb-grad",
                           "luv-grad",
                           "rgb-dot16",
                           "rgb-dot17",
                           "rgb-dot18",
                           "luv-dot16",
                           "luv-dot17",
                           "luv-dot18" })
  {
    const std::string name = std::string("cli_render_") + tf + ".png";
    const Result r =
      RunColorvol("render '" + in + "' -o " + name + " --tf " + tf + " --size 40x32 --quiet --background blue");
    ASSERT_EQ(r.code, 0) << tf << ": " << r.err;
    auto png = ColorVolumeTest::ReadImage<itk::Image<itk::RGBAPixel<unsigned char>, 2>>(Out(name));
    EXPECT_EQ(png->GetLargestPossibleRegion().GetSize(), (itk::Size<2>{ { 40, 32 } }));
    EXPECT_GT(png->GetPixel({ { 20, 16 } })[3], 0) << tf << ": the body is visible";
    EXPECT_EQ(png->GetPixel({ { 0, 0 } })[3], 0) << tf << ": the medium is transparent";
  }
  // View, shading, shadows, crop, clip, perspective and the progress bar.
  const Result r =
    RunColorvol("render '" + in +
                "' -o cli_render_options.png --view 1,1,-1 --up 0,0,1 --shading off --shadows on --crop 0,0,0,40,30,11"
                " --clip 24,20,12,-1,0,0 --perspective --sample-distance 0.7 --zoom 1.5 --scale 0.05 --exponent 1.3"
                " --size 24");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("100%"), std::string::npos) << "progress bar on stderr: " << r.err;
  // An oblique view at the middles of its segments differs from the default (eight parts each).
  const std::string oblique = "render '" + in + "' --view 1,0.3,-0.4 --size 32 --quiet --background blue -o ";
  ASSERT_EQ(RunColorvol(oblique + "cli_oblique_parts.png").code, 0);
  ASSERT_EQ(RunColorvol(oblique + "cli_oblique_middles.png --oblique-parts off").code, 0);
  auto parts = ColorVolumeTest::ReadImage<itk::Image<itk::RGBAPixel<unsigned char>, 2>>(Out("cli_oblique_parts.png"));
  auto middles =
    ColorVolumeTest::ReadImage<itk::Image<itk::RGBAPixel<unsigned char>, 2>>(Out("cli_oblique_middles.png"));
  EXPECT_FALSE(ColorVolumeTest::BitIdentical(parts.GetPointer(), middles.GetPointer()));
  ExpectFailure(oblique + "cli_oblique_bad.png --oblique-parts maybe", 2, "--oblique-parts");
  // Parts cut at the faces of cells differ from whole parts (and --face-pieces off is the default).
  ASSERT_EQ(RunColorvol(oblique + "cli_oblique_pieces.png --face-pieces on").code, 0);
  ASSERT_EQ(RunColorvol(oblique + "cli_oblique_whole.png --face-pieces off").code, 0);
  auto pieces = ColorVolumeTest::ReadImage<itk::Image<itk::RGBAPixel<unsigned char>, 2>>(Out("cli_oblique_pieces.png"));
  auto whole = ColorVolumeTest::ReadImage<itk::Image<itk::RGBAPixel<unsigned char>, 2>>(Out("cli_oblique_whole.png"));
  EXPECT_FALSE(ColorVolumeTest::BitIdentical(parts.GetPointer(), pieces.GetPointer()));
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(parts.GetPointer(), whole.GetPointer()));
  ExpectFailure(oblique + "cli_oblique_bad.png --face-pieces 2", 2, "--face-pieces");
  // The eye inside the volume (--camera-distance 2): by default (auto) its parts are cut at the
  // faces of cells, as with --face-pieces on; off differs.
  const std::string inside = "render '" + in +
                             "' --view 1,0.3,-0.4 --perspective --view-angle 70 --camera-distance 2 --size 32 --quiet "
                             "--background blue -o ";
  ASSERT_EQ(RunColorvol(inside + "cli_inside_auto.png").code, 0);
  ASSERT_EQ(RunColorvol(inside + "cli_inside_on.png --face-pieces on").code, 0);
  ASSERT_EQ(RunColorvol(inside + "cli_inside_off.png --face-pieces off").code, 0);
  using RGBA8 = itk::Image<itk::RGBAPixel<unsigned char>, 2>;
  auto insideAuto = ColorVolumeTest::ReadImage<RGBA8>(Out("cli_inside_auto.png"));
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(insideAuto.GetPointer(),
                                            ColorVolumeTest::ReadImage<RGBA8>(Out("cli_inside_on.png")).GetPointer()));
  EXPECT_FALSE(ColorVolumeTest::BitIdentical(
    insideAuto.GetPointer(), ColorVolumeTest::ReadImage<RGBA8>(Out("cli_inside_off.png")).GetPointer()));
  ExpectFailure(inside + "cli_inside_bad.png --view-angle 180", 1, "ViewAngle");
  ExpectFailure(inside + "cli_inside_bad.png --camera-distance -1", 1, "CameraDistance");
}

TEST(colorvol, OpacityWritesFeatureVolumes)
{
  const std::string in = PhantomFile();
  const Result r = RunColorvol("opacity '" + in + "' -o cli_opacity.mha --gradient cli_gradient.mha --tf luv-dot18");
  ASSERT_EQ(r.code, 0) << r.err;
  auto opacity = ColorVolumeTest::ReadImage<itk::Image<float, 3>>(Out("cli_opacity.mha"));
  auto gradient = ColorVolumeTest::ReadImage<itk::Image<itk::Vector<float, 3>, 3>>(Out("cli_gradient.mha"));
  EXPECT_EQ(opacity->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 48, 40, 12 } }));
  EXPECT_EQ(gradient->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 48, 40, 12 } }));
  float largest = 0;
  for (size_t i = 0; i < 48 * 40 * 12; ++i)
  {
    largest = std::max(largest, opacity->GetBufferPointer()[i]);
  }
  EXPECT_GT(largest, 0.1f);
  EXPECT_LE(largest, 1.0f);
  ExpectFailure("opacity '" + in + "' -o cli_op2.mha --tf u --gradient cli_g2.mha", 2, "--gradient needs a gradient");
}

// phantom:WxHxD generates in memory what colorvol phantom writes: the same opacity, voxel for
// voxel, with or without --slices (which generates only those slices).
TEST(colorvol, PhantomAsInput)
{
  const std::string in = PhantomFile(); // 48 x 40 x 12, spacing 1,1,2
  ASSERT_EQ(RunColorvol("opacity '" + in + "' -o cli_ph_file.mha --tf luv-dot18 --slices 3-9").code, 0);
  const Result r =
    RunColorvol("opacity phantom:48x40x12 --spacing 1,1,2 -o cli_ph_mem.mha --tf luv-dot18 --slices 3-9");
  ASSERT_EQ(r.code, 0) << r.err;
  using Opacity = itk::Image<float, 3>;
  const auto fromFile = ColorVolumeTest::ReadImage<Opacity>(Out("cli_ph_file.mha"));
  const auto inMemory = ColorVolumeTest::ReadImage<Opacity>(Out("cli_ph_mem.mha"));
  EXPECT_EQ(inMemory->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 48, 40, 7 } }));
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(fromFile.GetPointer(), inMemory.GetPointer()));
  // Negative control: a deeper phantom bends its bone and swells its body along another extent.
  ASSERT_EQ(
    RunColorvol("opacity phantom:48x40x13 --spacing 1,1,2 -o cli_ph_other.mha --tf luv-dot18 --slices 3-9").code, 0);
  EXPECT_FALSE(ColorVolumeTest::BitIdentical(
    fromFile.GetPointer(), ColorVolumeTest::ReadImage<Opacity>(Out("cli_ph_other.mha")).GetPointer()));
}

TEST(colorvol, RenderInBricksEqualsTheWholeRender)
{
  // The streamed phantom rendered in bricks of 16 within a budget of a few bricks, and from the
  // same phantom read from a file with the records whole: the same PNG (compare, 0 codes).
  const std::string in = PhantomFile(); // 48 x 40 x 12, spacing 1,1,2
  const std::string options = " --tf luv-dot18 --size 64 --view 0.3,1,-0.4";
  Result r = RunColorvol("render '" + in + "' -o cli_bricks_whole.png --quiet" + options);
  ASSERT_EQ(r.code, 0) << r.err;
  r = RunColorvol("render phantom:48x40x12 --spacing 1,1,2 -o cli_bricks.png --brick-size 16 --memory-budget 300K" +
                  options);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("bricks of 16^3 built"), std::string::npos) << r.err;
  EXPECT_EQ(RunColorvol("compare cli_bricks_whole.png cli_bricks.png").code, 0);
  // Negative control: another view differs.
  ASSERT_EQ(RunColorvol("render phantom:48x40x12 --spacing 1,1,2 -o cli_bricks_other.png --brick-size 16 --quiet "
                        "--tf luv-dot18 --size 64 --view 0.3,1,-0.35")
              .code,
            0);
  EXPECT_EQ(RunColorvol("compare cli_bricks_whole.png cli_bricks_other.png").code, 1);
}

TEST(colorvol, OneProgressBarOverEveryPhase)
{
  // render, whole: the opacity, then the rays, then the file, one bar rising to 100%; in bricks
  // one phase for both; opacity: the opacity, then the file; --quiet: no bar.
  const std::string in = PhantomFile();
  const auto phases = [](const std::string & err) {
    // The phase names in the order the bar shows them, and its percentages never going back.
    std::vector<std::string> names;
    int last = -1;
    bool monotone = true;
    std::istringstream lines(err);
    std::string line;
    while (std::getline(lines, line, '\r'))
    {
      const size_t colon = line.find(": "), open = line.find(" ["), close = line.find("] ");
      if (colon == std::string::npos || open == std::string::npos || close == std::string::npos)
      {
        continue;
      }
      const std::string name = line.substr(colon + 2, open - colon - 2);
      if (names.empty() || names.back() != name)
      {
        names.push_back(name);
      }
      const int percent = std::atoi(line.c_str() + close + 2);
      monotone = monotone && percent >= last;
      last = percent;
    }
    return std::make_pair(names, monotone && last == 100);
  };
  Result r = RunColorvol("render '" + in + "' -o cli_progress.png --tf luv-dot18 --size 48");
  ASSERT_EQ(r.code, 0) << r.err;
  auto seen = phases(r.err);
  EXPECT_TRUE(seen.second) << "a bar that rises to 100%: " << r.err;
  EXPECT_EQ(seen.first, (std::vector<std::string>{ "opacity", "rendering", "writing" })) << r.err;
  r = RunColorvol("render phantom:48x40x12 -o cli_progress_bricks.png --tf luv-dot18 --size 48 --brick-size 16");
  ASSERT_EQ(r.code, 0) << r.err;
  seen = phases(r.err);
  EXPECT_TRUE(seen.second) << r.err;
  EXPECT_EQ(seen.first, (std::vector<std::string>{ "opacity and rendering, brick by brick", "writing" })) << r.err;
  r = RunColorvol("opacity '" + in + "' -o cli_progress.mha --tf luv-dot18");
  ASSERT_EQ(r.code, 0) << r.err;
  seen = phases(r.err);
  EXPECT_TRUE(seen.second) << r.err;
  ASSERT_FALSE(seen.first.empty()) << r.err;
  EXPECT_EQ(seen.first.back(), "writing") << r.err;
  EXPECT_NE(std::find(seen.first.begin(), seen.first.end(), "opacity"), seen.first.end()) << r.err;
  // Negative control: --quiet shows none.
  r = RunColorvol("opacity '" + in + "' -o cli_progress_quiet.mha --tf luv-dot18 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(phases(r.err).first.empty()) << r.err;
  EXPECT_EQ(r.err.find('['), std::string::npos) << r.err;
}

TEST(colorvol, AnUncompressedMetaImageOrRawNrrdIsReadBrickByBrick)
{
  // The phantom file rewritten uncompressed is streamed into the bricked caster (each brick read
  // from the file as its rays reach it): the same PNG as the whole render of the compressed file;
  // negative control: another view differs.
  const std::string in = PhantomFile();
  const auto image = ColorVolumeTest::ReadImage<itk::Image<itk::RGBPixel<unsigned char>, 3>>(in);
  ColorVolumeTest::WriteImage(image.GetPointer(), Out("cli_raw_phantom.mha"), false);
  const std::string options = " --tf luv-dot18 --size 64 --view 0.3,1,-0.4 --quiet";
  Result r = RunColorvol("render '" + in + "' -o cli_raw_whole.png" + options);
  ASSERT_EQ(r.code, 0) << r.err;
  r = RunColorvol("render cli_raw_phantom.mha -o cli_raw_bricks.png --brick-size 16 --memory-budget 300K" + options);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(RunColorvol("compare cli_raw_whole.png cli_raw_bricks.png").code, 0);
  ASSERT_EQ(RunColorvol("render cli_raw_phantom.mha -o cli_raw_other.png --brick-size 16 --quiet --tf luv-dot18 "
                        "--size 64 --view 0.3,1,-0.35")
              .code,
            0);
  EXPECT_EQ(RunColorvol("compare cli_raw_whole.png cli_raw_other.png").code, 1);
  // The compressed file cannot stream: read whole, its 23,040 voxels need 161 KB, more than a
  // 100 KB budget (the uncompressed one renders within it).
  ExpectFailure("render '" + in + "' -o cli_raw_refused.png --memory-budget 100K --quiet",
                1,
                "cannot be read region by region (only uncompressed MetaImage and raw NRRD stream)",
                "cli_raw_refused.png");
  r = RunColorvol("render cli_raw_phantom.mha -o cli_raw_small.png --memory-budget 100K --brick-size 8" + options);
  EXPECT_EQ(r.code, 0) << r.err;
  // Raw NRRD, attached (.nrrd) and detached (.nhdr + .raw), streams the same way
  // (StreamingNrrdImageIO): within the 100 KB budget, the same PNG as the small MetaImage render;
  // a gzip-compressed NRRD is refused like the compressed MetaImage.
  for (const std::string name : { "cli_raw_phantom.nrrd", "cli_raw_phantom.nhdr" })
  {
    ColorVolumeTest::WriteImage(image.GetPointer(), Out(name), false);
    r = RunColorvol("render " + name + " -o cli_raw_nrrd.png --memory-budget 100K --brick-size 8" + options);
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    EXPECT_EQ(RunColorvol("compare cli_raw_small.png cli_raw_nrrd.png").code, 0) << name;
  }
  ColorVolumeTest::WriteImage(image.GetPointer(), Out("cli_gzip_phantom.nrrd"), true);
  ExpectFailure("render cli_gzip_phantom.nrrd -o cli_raw_refused.png --memory-budget 100K --quiet",
                1,
                "cannot be read region by region",
                "cli_raw_refused.png");
}

namespace
{
/** The pixel (x, y) of \a path as OpenImageIO's own reader gives it, as float RGBA in [0, 1]:
 * with its defaults (unassociated files come back premultiplied), or with \a straight the
 * values as stored ("oiio:UnassociatedAlpha"). */
std::vector<float>
ReadAllWithOpenImageIO(const std::string & path, bool straight = false, int * width = nullptr);

std::vector<float>
ReadWithOpenImageIO(const std::string & path, int x, int y, bool straight = false)
{
  int width = 0;
  const std::vector<float> pixels = ReadAllWithOpenImageIO(path, straight, &width);
  const size_t at = (size_t(y) * size_t(width) + size_t(x)) * 4;
  if (pixels.size() < at + 4)
  {
    ADD_FAILURE() << path << " has no pixel " << x << "," << y;
    return {};
  }
  return std::vector<float>(pixels.begin() + long(at), pixels.begin() + long(at) + 4);
}

/** Every pixel of the RGBA file \a path as OpenImageIO reads it (see ReadWithOpenImageIO), row by
 * row; \a width receives its width. */
std::vector<float>
ReadAllWithOpenImageIO(const std::string & path, bool straight, int * width)
{
  OIIO::ImageSpec config;
  if (straight)
  {
    config.attribute("oiio:UnassociatedAlpha", 1);
  }
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in)
  {
    ADD_FAILURE() << "OpenImageIO cannot open " << path << ": " << OIIO::geterror();
    return {};
  }
  const OIIO::ImageSpec & spec = in->spec();
  std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
  EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data())) << in->geterror();
  EXPECT_EQ(spec.nchannels, 4) << path;
  if (spec.nchannels != 4)
  {
    return {};
  }
  if (width)
  {
    *width = spec.width;
  }
  return pixels;
}
} // namespace

TEST(colorvol, EachFileFormatGetsTheAlphaConventionItDeclares)
{
  // A uniform 33^3 cube of color (200, 120, 80), --tf L --scale 0.02, no shading, 1 mm voxels:
  // every voxel's opacity is a = 0.02 L*/100 (L* from the CIE formulas of sRGB), and the centre
  // ray crosses 32 mm of it at one sample per mm, so by Beer-Lambert its alpha is
  // A = 1 - (1 - a)^32 and its premultiplied color C A. Written to PNG and TIFF (straight color)
  // and OpenEXR (associated float), each read back by OpenImageIO's own reader with its defaults
  // (which premultiplies an unassociated file) gives C A within one code; PNG read as stored
  // holds C itself. Negative control: a PNG holding C A (the premultiplied color) reads as C A^2,
  // many codes off.
  const unsigned char rgb[3] = { 200, 120, 80 };
  const auto cube = ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 3>(
    itk::Size<3>{ { 33, 33, 33 } }, [&](const itk::Index<3> &) { return itk::RGBPixel<unsigned char>(rgb); });
  ColorVolumeTest::WriteImage(cube.GetPointer(), Out("cli_alpha_cube.mha"));
  const auto linear = [](double c) {
    c /= 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  const double Y = 0.2126729 * linear(200) + 0.7151522 * linear(120) + 0.0721750 * linear(80);
  const double L = Y > 216.0 / 24389.0 ? 116.0 * std::cbrt(Y) - 16.0 : Y * 24389.0 / 27.0;
  const double a = 0.02 * L / 100.0;
  const double A = 1.0 - std::pow(1.0 - a, 32.0);
  const double C[3] = { 200.0 / 255.0, 120.0 / 255.0, 80.0 / 255.0 };
  ASSERT_GT(A, 0.2);
  ASSERT_LT(A, 0.6);
  const double code = 1.0 / 255.0 + 1e-6;
  for (const std::string ext : { ".png", ".tif", ".exr" })
  {
    const std::string name = "cli_alpha" + ext;
    const Result r = RunColorvol("render cli_alpha_cube.mha -o " + name +
                                 " --tf L --scale 0.02 --shading off --background none --size 33 --quiet");
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    const auto px = ReadWithOpenImageIO(Out(name), 16, 16);
    ASSERT_EQ(px.size(), 4u) << name;
    EXPECT_NEAR(px[3], A, code) << name;
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(px[k], C[k] * A, code) << name << " channel " << k;
    }
  }
  const auto stored = ReadWithOpenImageIO(Out("cli_alpha.png"), 16, 16, true);
  ASSERT_EQ(stored.size(), 4u);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(stored[k], C[k], code) << "the PNG's straight color, channel " << k;
  }
  // Negative control: the premultiplied color stored as if straight.
  auto wrong = ColorVolumeTest::MakeImage<itk::RGBAPixel<unsigned char>, 2>(
    itk::Size<2>{ { 33, 33 } }, [&](const itk::Index<2> &) {
      itk::RGBAPixel<unsigned char> p;
      for (int k = 0; k < 3; ++k)
      {
        p[k] = static_cast<unsigned char>(std::lround(255.0 * C[k] * A));
      }
      p[3] = static_cast<unsigned char>(std::lround(255.0 * A));
      return p;
    });
  ColorVolumeTest::WriteImage(wrong.GetPointer(), Out("cli_alpha_wrong.png"));
  const auto squared = ReadWithOpenImageIO(Out("cli_alpha_wrong.png"), 16, 16);
  ASSERT_EQ(squared.size(), 4u);
  EXPECT_GT(std::abs(squared[0] - C[0] * A), 20.0 / 255.0) << "a premultiplied PNG reads as C A^2";
}

namespace
{
uint32_t
Crc32(const std::string & bytes)
{
  uint32_t crc = 0xffffffffu;
  for (const char ch : bytes)
  {
    crc ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k)
    {
      crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
  }
  return ~crc;
}

std::string
BigEndian32(uint32_t v)
{
  return std::string{ char(v >> 24), char(v >> 16), char(v >> 8), char(v) };
}

/** A PNG chunk: length, type, data and CRC. */
std::string
Chunk(const std::string & type, const std::string & data)
{
  return BigEndian32(uint32_t(data.size())) + type + data + BigEndian32(Crc32(type + data));
}
} // namespace

TEST(colorvol, APNGDeclaringMorePixelsThanItCanHoldFailsBeforeAllocating)
{
  // A valid PNG header declaring 60000 x 60000 RGB pixels (10.8 GB), then 9 KB of image data (a
  // zlib stream of stored blocks: three rows) and no end: refused from its header, in one line
  // naming the file and the declared size, before any pixel is allocated. Negative control: the
  // same construction declaring 60 x 60 pixels is not refused for its size.
  for (const unsigned width : { 60000u, 60u })
  {
    std::string ihdr = BigEndian32(width) + BigEndian32(width) + std::string{ 8, 2, 0, 0, 0 };
    std::string row(1 + 3 * size_t(std::min(width, 3000u)), '\x40');
    row[0] = 0; // filter: none
    std::string zlib = "\x78\x01";
    for (int r = 0; r < 3; ++r)
    {
      const uint16_t n = uint16_t(row.size());
      zlib += std::string{ 0, char(n & 0xff), char(n >> 8), char(~n & 0xff), char((~n >> 8) & 0xff) } + row;
    }
    const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + Chunk("IHDR", ihdr) + Chunk("IDAT", zlib);
    std::ofstream(Out("cli_declared.png"), std::ios::binary) << png;
    const Result r = RunColorvol("opacity cli_declared.png -o cli_declared.mha --quiet");
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    const bool refusedForSize = r.err.find("declares 60000x60000 pixels") != std::string::npos;
    EXPECT_EQ(refusedForSize, width == 60000u) << r.err;
    EXPECT_NE(r.err.find("cli_declared.png"), std::string::npos) << r.err;
  }
}

/** L* of the 8-bit sRGB color \a rgb, from the CIE formulas (D65). */
double
LStar(const unsigned char rgb[3])
{
  const auto linear = [](double c) {
    c /= 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  const double Y = 0.2126729 * linear(rgb[0]) + 0.7151522 * linear(rgb[1]) + 0.0721750 * linear(rgb[2]);
  return Y > 216.0 / 24389.0 ? 116.0 * std::cbrt(Y) - 16.0 : Y * 24389.0 / 27.0;
}

/** Renders \a in (a uniform volume of the 8-bit color \a rgb, 1 mm voxels, at least 33 voxels
 * along x) from the left at 33 x 33, --tf L --scale 0.02, no shading, and expects the centre pixel
 * to be Beer-Lambert's: alpha 1 - (1 - a)^32 (a = 0.02 L* / 100, 32 mm between the first and
 * last voxel centres), straight color \a rgb, as OpenImageIO reads the PNG back. */
void
ExpectUniformRendering(const std::string & in, const unsigned char rgb[3], const std::string & what)
{
  const std::string out = "cli_uniform_" + std::to_string(std::hash<std::string>()(in) % 100000) + ".png";
  const Result r = RunColorvol("render '" + in + "' -o " + out +
                               " --tf L --scale 0.02 --shading off --background none --quiet --view left --size 33");
  ASSERT_EQ(r.code, 0) << what << ": " << r.err;
  const auto px = ReadWithOpenImageIO(Out(out), 16, 16, true);
  ASSERT_EQ(px.size(), 4u) << what;
  const double A = 1.0 - std::pow(1.0 - 0.02 * LStar(rgb) / 100.0, 32.0);
  EXPECT_NEAR(px[3], A, 1.0 / 255.0 + 1e-6) << what;
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(px[k], A > 0 ? rgb[k] / 255.0 : 0.0, 1.0 / 255.0 + 1e-6) << what << ", channel " << k;
  }
}

TEST(colorvol, HardGeometriesEndToEnd)
{
  // Uniform volumes of color (200, 120, 80), --tf L --scale s, no shading, 1 mm voxels, read back
  // by OpenImageIO (straight color as stored). A ray crossing a length l (mm, voxel centre to
  // voxel centre) has alpha 1 - (1 - a)^l, a = min(1, s L* / 100) with L* from the CIE formulas,
  // and, wherever alpha > 0, the straight color (200, 120, 80); a ray crossing nothing is (0, 0, 0,
  // 0). Cases: a slab one voxel thick along each axis seen face on (no length: transparent) and
  // edge on (33 mm), a 1 x 1 x 33 column along its axis, a 1 x 1 rendering, alpha exactly 1 in
  // every voxel (A = 1 exactly), and a camera exactly along the cube's diagonal (32 sqrt(3) mm).
  const unsigned char rgb[3] = { 200, 120, 80 };
  const double Lstar = LStar(rgb);
  const auto volume = [&](const std::string & name, itk::Size<3> size) {
    const auto image = ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 3>(
      size, [&](const itk::Index<3> &) { return itk::RGBPixel<unsigned char>(rgb); });
    ColorVolumeTest::WriteImage(image.GetPointer(), Out(name));
  };
  volume("cli_hard_z.mha", { { 33, 33, 1 } });
  volume("cli_hard_x.mha", { { 1, 33, 33 } });
  volume("cli_hard_y.mha", { { 33, 1, 33 } });
  volume("cli_hard_column.mha", { { 1, 1, 33 } });
  volume("cli_hard_cube.mha", { { 33, 33, 33 } });
  struct Case
  {
    std::string in, view, size;
    double scale, length; // length < 0: transparent
    int x, y;
  };
  const double diagonal = 32.0 * std::sqrt(3.0);
  const std::vector<Case> cases = { { "cli_hard_z.mha", "superior", "33", 0.02, -1, 16, 16 },
                                    { "cli_hard_z.mha", "left", "33", 0.02, 32, 16, 16 },
                                    { "cli_hard_x.mha", "left", "33", 0.02, -1, 16, 16 },
                                    { "cli_hard_x.mha", "anterior", "33", 0.02, 32, 16, 16 },
                                    { "cli_hard_y.mha", "anterior", "33", 0.02, -1, 16, 16 },
                                    { "cli_hard_y.mha", "superior", "33", 0.02, 32, 16, 16 },
                                    { "cli_hard_column.mha", "superior", "33", 0.02, 32, 16, 16 },
                                    { "cli_hard_cube.mha", "left", "1", 0.02, 32, 0, 0 },
                                    { "cli_hard_cube.mha", "left", "33", 100.0, 32, 16, 16 },
                                    { "cli_hard_cube.mha", "1,1,1", "33", 0.02, diagonal, 16, 16 } };
  int n = 0;
  for (const Case & c : cases)
  {
    const std::string out = "cli_hard_" + std::to_string(n++) + ".png";
    const Result r = RunColorvol("render " + c.in + " -o " + out + " --tf L --scale " + std::to_string(c.scale) +
                                 " --shading off --background none --quiet --view " + c.view + " --size " + c.size);
    ASSERT_EQ(r.code, 0) << c.in << " " << c.view << ": " << r.err;
    const auto px = ReadWithOpenImageIO(Out(out), c.x, c.y, true);
    ASSERT_EQ(px.size(), 4u);
    const double a = std::min(1.0, c.scale * Lstar / 100.0);
    const double A = c.length < 0 ? 0.0 : 1.0 - std::pow(1.0 - a, c.length);
    const std::string what = c.in + " from " + c.view + " at " + c.size;
    EXPECT_NEAR(px[3], A, 1.0 / 255.0 + 1e-6) << what;
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(px[k], A > 0 ? rgb[k] / 255.0 : 0.0, 1.0 / 255.0 + 1e-6) << what << ", channel " << k;
      EXPECT_TRUE(std::isfinite(px[k])) << what;
    }
    if (c.scale > 1.0)
    {
      EXPECT_EQ(px[3], 1.0f) << what << ": alpha 1 in every voxel composites to exactly 1";
    }
  }
}

TEST(colorvol, SixteenBitAndFloatInputsAtTheirExtremes)
{
  // 16-bit and float RGB volumes (MetaImage, a multi-page TIFF, a stack of linear-light OpenEXR
  // slices), each uniform, rendered as ExpectUniformRendering does: each must render as the 8-bit
  // color the rule gives, computed here from the values: 16-bit v -> round(v / 257); float v ->
  // round(255 clamp(v, 0, 1)) with NaN and -inf 0, +inf 255; OpenEXR (linear light) encoded with
  // the sRGB curve first. Negative control: ITK's cast (the low byte, or 0 and 1 for floats) would
  // give a color that is not the expected one.
  using RGB16 = itk::RGBPixel<unsigned short>;
  using RGBF = itk::RGBPixel<float>;
  const itk::Size<3> size{ { 33, 9, 9 } };
  const auto round16 = [](unsigned int v) { return static_cast<unsigned char>(std::lround(v / 257.0)); };
  const auto roundf = [](double v) {
    return static_cast<unsigned char>(std::isnan(v) ? 0 : std::lround(255.0 * std::min(1.0, std::max(0.0, v))));
  };
  const auto srgb = [](double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; };
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case16
  {
    unsigned short v[3];
  };
  int n = 0;
  for (const Case16 & c :
       { Case16{ { 65535, 32768, 0 } }, Case16{ { 0, 32767, 65535 } }, Case16{ { 51400, 30840, 20560 } } })
  {
    const unsigned char expected[3] = { round16(c.v[0]), round16(c.v[1]), round16(c.v[2]) };
    if (n < 2) // the third case is multiples of 257, whose low byte is the 8-bit value
    {
      EXPECT_NE(static_cast<unsigned char>(c.v[1]), expected[1]) << "the cast would differ";
    }
    const RGB16 p(c.v);
    const auto image = ColorVolumeTest::MakeImage<RGB16, 3>(size, [&](const itk::Index<3> &) { return p; });
    const std::string mha = Out("cli_16bit_" + std::to_string(n) + ".mha");
    ColorVolumeTest::WriteImage(image.GetPointer(), mha, false);
    ExpectUniformRendering(mha, expected, "16-bit MetaImage " + std::to_string(n));
    // The same volume as a multi-page 16-bit TIFF, written by OpenImageIO's own writer.
    const std::string tif = Out("cli_16bit_" + std::to_string(n) + ".tif");
    {
      auto o = OIIO::ImageOutput::create(tif);
      ASSERT_TRUE(o);
      OIIO::ImageSpec spec(33, 9, 3, OIIO::TypeDesc::UINT16);
      std::vector<OIIO::ImageSpec> specs(9, spec);
      std::vector<unsigned short> page(33 * 9 * 3);
      for (size_t i = 0; i < page.size(); ++i)
      {
        page[i] = c.v[i % 3];
      }
      ASSERT_TRUE(o->open(tif, 9, specs.data())) << o->geterror();
      for (int z = 0; z < 9; ++z)
      {
        ASSERT_TRUE(z == 0 || o->open(tif, spec, OIIO::ImageOutput::AppendSubimage)) << o->geterror();
        ASSERT_TRUE(o->write_image(OIIO::TypeDesc::UINT16, page.data())) << o->geterror();
      }
      ASSERT_TRUE(o->close());
    }
    ExpectUniformRendering(tif, expected, "16-bit multi-page TIFF " + std::to_string(n));
    ++n;
  }
  struct CaseF
  {
    double v[3];
  };
  for (const CaseF & c : { CaseF{ { 2.0, 0.5, -inf } }, CaseF{ { nan, inf, 0.25 } }, CaseF{ { 1.0, -1.0, 0.75 } } })
  {
    const unsigned char expected[3] = { roundf(c.v[0]), roundf(c.v[1]), roundf(c.v[2]) };
    const RGBF p(std::array<float, 3>{ { float(c.v[0]), float(c.v[1]), float(c.v[2]) } }.data());
    const auto image = ColorVolumeTest::MakeImage<RGBF, 3>(size, [&](const itk::Index<3> &) { return p; });
    const std::string mha = Out("cli_float_" + std::to_string(n) + ".mha");
    ColorVolumeTest::WriteImage(image.GetPointer(), mha);
    ExpectUniformRendering(mha, expected, "float MetaImage " + std::to_string(n));
    // A stack of OpenEXR slices: linear light, so the values are sRGB-encoded before rounding.
    const std::string dir = Out("cli_exr_" + std::to_string(n));
    std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
    for (int z = 0; z < 9; ++z)
    {
      auto o = OIIO::ImageOutput::create("x.exr");
      ASSERT_TRUE(o);
      std::vector<float> pixels(33 * 9 * 3);
      for (size_t i = 0; i < pixels.size(); ++i)
      {
        pixels[i] = float(c.v[i % 3]);
      }
      const std::string file = dir + "/s" + std::to_string(z) + ".exr";
      ASSERT_TRUE(o->open(file, OIIO::ImageSpec(33, 9, 3, OIIO::TypeDesc::FLOAT)) &&
                  o->write_image(OIIO::TypeDesc::FLOAT, pixels.data()) && o->close())
        << o->geterror();
    }
    const unsigned char encoded[3] = { roundf(std::isnan(c.v[0]) ? nan : srgb(std::max(0.0, std::min(1.0, c.v[0])))),
                                       roundf(std::isnan(c.v[1]) ? nan : srgb(std::max(0.0, std::min(1.0, c.v[1])))),
                                       roundf(std::isnan(c.v[2]) ? nan : srgb(std::max(0.0, std::min(1.0, c.v[2])))) };
    ExpectUniformRendering(dir, encoded, "linear OpenEXR stack " + std::to_string(n));
    ++n;
  }
}

TEST(colorvol, NonFiniteFloatVoxelsAreReadAsZeroAndSaidSo)
{
  // A float volume of (200, 120, 80) / 255 with three voxels holding a NaN, a +inf and a -inf
  // component: the tool says how many components were not finite, the rendering and the opacity
  // file hold only finite values in [0, 1], and the read-as-0 (or 255) voxels, edges in the color,
  // do get opacity (the voxels were read, not dropped).
  using RGBF = itk::RGBPixel<float>;
  const double inf = std::numeric_limits<double>::infinity();
  const auto image = ColorVolumeTest::MakeImage<RGBF, 3>(itk::Size<3>{ { 17, 9, 9 } }, [&](const itk::Index<3> & i) {
    float v[3] = { 200 / 255.0f, 120 / 255.0f, 80 / 255.0f };
    if (i[1] == 4 && i[2] == 4 && i[0] >= 6 && i[0] <= 8)
    {
      v[i[0] - 6] = float(i[0] == 6 ? std::numeric_limits<double>::quiet_NaN() : i[0] == 7 ? inf : -inf);
    }
    return RGBF(v);
  });
  ColorVolumeTest::WriteImage(image.GetPointer(), Out("cli_nonfinite.mha"));
  Result r = RunColorvol("render cli_nonfinite.mha -o cli_nonfinite.png --tf luv-dot18 --size 33 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("holds 3 NaN or infinite components"), std::string::npos) << r.err;
  const std::vector<float> rendering = ReadAllWithOpenImageIO(Out("cli_nonfinite.png"), true);
  ASSERT_EQ(rendering.size(), 33u * 33u * 4u);
  for (size_t i = 0; i < rendering.size(); ++i)
  {
    ASSERT_TRUE(std::isfinite(rendering[i]) && rendering[i] >= 0.0f && rendering[i] <= 1.0f) << "value " << i;
  }
  // --background none: a uniform volume is all medium to --background medium (the default).
  r = RunColorvol("opacity cli_nonfinite.mha -o cli_nonfinite_opacity.mha --tf luv-dot18 --background none --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  using FloatVolume = itk::Image<float, 3>;
  const auto opacity = ColorVolumeTest::ReadImage<FloatVolume>(Out("cli_nonfinite_opacity.mha"));
  itk::ImageRegionConstIterator<FloatVolume> it(opacity, opacity->GetBufferedRegion());
  float largest = 0.0f;
  for (; !it.IsAtEnd(); ++it)
  {
    ASSERT_TRUE(std::isfinite(it.Get())) << it.GetIndex();
    largest = std::max(largest, it.Get());
  }
  EXPECT_GT(largest, 0.0f) << "the edges of the read-as-0 voxels have opacity";
}

TEST(colorvol, AlphaZeroExceptOneVoxel)
{
  // A white volume (suppressed by --background white: opacity exactly 0) with one voxel of color
  // (200, 120, 80) at its centre, --tf L, rendered from the left at one pixel per voxel: pixel and
  // sample positions fall on voxel centres, so exactly one sample of one ray meets a non-zero
  // opacity, the voxel's own a = 0.02 L* / 100 at its full weight: that pixel has alpha a and the
  // voxel's straight color (its neighbours carry no opacity, so none of their white), and every
  // other pixel is exactly (0, 0, 0, 0).
  const unsigned char rgb[3] = { 200, 120, 80 };
  const auto image = ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 3>(
    itk::Size<3>{ { 33, 33, 33 } }, [&](const itk::Index<3> & i) {
      return i[0] == 16 && i[1] == 16 && i[2] == 16 ? itk::RGBPixel<unsigned char>(rgb)
                                                    : itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255));
    });
  ColorVolumeTest::WriteImage(image.GetPointer(), Out("cli_one_voxel.mha"));
  const Result r = RunColorvol("render cli_one_voxel.mha -o cli_one_voxel.png --tf L --scale 0.02 --shading off "
                               "--background white --quiet --view left --size 33");
  ASSERT_EQ(r.code, 0) << r.err;
  const double a = 0.02 * LStar(rgb) / 100.0;
  const std::vector<float> rendering = ReadAllWithOpenImageIO(Out("cli_one_voxel.png"), true);
  ASSERT_EQ(rendering.size(), 33u * 33u * 4u);
  for (int y = 0; y < 33; ++y)
  {
    for (int x = 0; x < 33; ++x)
    {
      const std::vector<float> px(rendering.begin() + (y * 33 + x) * 4, rendering.begin() + (y * 33 + x) * 4 + 4);
      if (x == 16 && y == 16)
      {
        EXPECT_NEAR(px[3], a, 1.0 / 255.0 + 1e-6);
        for (int k = 0; k < 3; ++k)
        {
          EXPECT_NEAR(px[k], rgb[k] / 255.0, 1.0 / 255.0 + 1e-6) << "channel " << k;
        }
        continue;
      }
      EXPECT_EQ(px, std::vector<float>(4, 0.0f)) << x << "," << y;
    }
  }
}

TEST(colorvol, AnOutputThatIsAFolderIsRefusedNamingIt)
{
  std::system(("mkdir -p '" + Out("cli_out_folder") + "'").c_str());
  ExpectFailure("render '" + PhantomFile() + "' -o cli_out_folder --quiet", 1, "output 'cli_out_folder' is a folder");
  ExpectFailure(
    "opacity '" + PhantomFile() + "' -o cli_out_folder/ --quiet", 1, "output 'cli_out_folder/' is a folder");
}

TEST(colorvol, ASliceStackIsDecodedBrickByBrick)
{
  // The phantom's 12 slices as PNGs: rendered in bricks of 16 from the stack (the caster pulls
  // each brick's slices through the slice reader, which keeps them decoded within half the budget),
  // with --slices, --region and --spacing, gives the PNG of the same voxels read whole from a
  // compressed MetaImage; negative control: another view differs.
  const std::string dir = Out("cli_brick_slices");
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  using RGBVolume = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  auto volume = ColorVolumeTest::ReadImage<RGBVolume>(PhantomFile());
  const auto size = volume->GetLargestPossibleRegion().GetSize();
  ASSERT_EQ(size[2], 12u);
  for (int z = 0; z < 12; ++z)
  {
    auto slice = ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 2>(
      itk::Size<2>{ { size[0], size[1] } }, [&](const itk::Index<2> & i) {
        return volume->GetPixel({ { i[0], i[1], z } });
      });
    char name[64];
    std::snprintf(name, sizeof(name), "/s%03d.png", 100 + z);
    ColorVolumeTest::WriteImage(slice.GetPointer(), dir + name);
  }
  // The same voxels as one volume: slices 102-110, in-plane 5,3,36,30.
  const auto part = ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 3>(
    itk::Size<3>{ { 36, 30, 9 } }, [&](const itk::Index<3> & i) {
      return volume->GetPixel({ { 5 + i[0], 3 + i[1], 2 + i[2] } });
    });
  ColorVolumeTest::WriteImage(part.GetPointer(), Out("cli_brick_part.mha"), true);
  const std::string options = " --tf luv-dot18 --size 64 --view 0.3,1,-0.4 --spacing 1,1.5,2 --quiet";
  Result r = RunColorvol("render cli_brick_part.mha -o cli_brick_whole.png" + options);
  ASSERT_EQ(r.code, 0) << r.err;
  r = RunColorvol("render '" + dir +
                  "' -o cli_brick_stack.png --brick-size 16 --memory-budget 400K --slices 102-110 "
                  "--region 5,3,36,30" +
                  options);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(RunColorvol("compare cli_brick_whole.png cli_brick_stack.png").code, 0);
  r = RunColorvol("render '" + dir +
                  "' -o cli_brick_other.png --brick-size 16 --memory-budget 400K --slices 102-110 "
                  "--region 5,3,36,30 --tf luv-dot18 --size 64 --view 0.3,1,-0.35 --spacing 1,1.5,2 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(RunColorvol("compare cli_brick_whole.png cli_brick_other.png").code, 1);
}

TEST(colorvol, SliceStacksFromFolderGlobAndPattern)
{
  // Three numbered slices of the phantom as PNGs, in a folder of their own (numbers 8, 9, 10 so
  // that numeric order differs from string order).
  const std::string dir = Out("cli_slices");
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  auto volume = ColorVolumeTest::ReadImage<itk::Image<itk::RGBPixel<unsigned char>, 3>>(PhantomFile());
  for (int z = 0; z < 3; ++z)
  {
    auto slice = ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 2>(
      itk::Size<2>{ { 48, 40 } }, [&](const itk::Index<2> & i) {
        return volume->GetPixel({ { i[0], i[1], 4 + z } });
      });
    char name[64];
    std::snprintf(name, sizeof(name), "/s%03d.png", 8 + z);
    ColorVolumeTest::WriteImage(slice.GetPointer(), dir + name);
  }
  for (const std::string in : { dir, dir + "/s*.png", dir + "/s%03d.png" })
  {
    const Result r = RunColorvol("opacity '" + in + "' -o cli_stack.mha --spacing 1,1,2 --tf luv-grad");
    ASSERT_EQ(r.code, 0) << in << ": " << r.err;
    auto op = ColorVolumeTest::ReadImage<itk::Image<float, 3>>(Out("cli_stack.mha"));
    EXPECT_EQ(op->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 48, 40, 3 } })) << in;
    EXPECT_DOUBLE_EQ(op->GetSpacing()[2], 2.0);
  }
  const Result sub = RunColorvol("opacity '" + dir + "' -o cli_stack.mha --slices 9-10 --region 4,5,20,10");
  ASSERT_EQ(sub.code, 0) << sub.err;
  using FloatVolume = itk::Image<float, 3>;
  const auto subSize =
    ColorVolumeTest::ReadImage<FloatVolume>(Out("cli_stack.mha"))->GetLargestPossibleRegion().GetSize();
  EXPECT_EQ(subSize, (itk::Size<3>{ { 20, 10, 2 } }));
  const Result centre = RunColorvol("opacity '" + dir + "' -o cli_stack.mha --region center:16x8");
  ASSERT_EQ(centre.code, 0) << centre.err;
}

TEST(colorvol, RealHeadStack)
{
  COLORVOL_REQUIRE_DATA(folder, "vhp-head");
  const Result r =
    RunColorvol("render '" + folder +
                "' -o cli_head.png --spacing 1.32,1.32,5 --direction 1,-1,-1 --region auto --slices 1100-1160"
                " --background white --size 64 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  auto png = ColorVolumeTest::ReadImage<itk::Image<itk::RGBAPixel<unsigned char>, 2>>(Out("cli_head.png"));
  EXPECT_GT(png->GetPixel({ { 32, 32 } })[3], 200);
}

TEST(colorvol, AFailedRunKeepsThePreviousOutput)
{
  const std::string in = PhantomFile();
  ASSERT_EQ(RunColorvol("render '" + in + "' -o cli_keep.png --size 16 --quiet").code, 0);
  const std::string before = Slurp(Out("cli_keep.png"));
  ASSERT_FALSE(before.empty());
  ExpectFailure("render '" + in + "' -o cli_keep.png --size 16 --tf bogus", 2, "--tf expects");
  EXPECT_EQ(Slurp(Out("cli_keep.png")), before);
  ExpectFailure("render '" + in + "' -o cli_keep.png --size 16 --view 0,0,0", 1, "ViewDirection");
  EXPECT_EQ(Slurp(Out("cli_keep.png")), before);
}

/** One bad input: how to make it (files in the test folder), the command, the exit code, the words
 * of its one-line message, and the output that must not appear. */
struct BadInput
{
  const char * name;
  std::function<void()> make;
  std::string args; // "IN" stands for a small phantom volume
  int code;
  std::string message;
  std::string noFile = "cli_bad.png";
  std::function<void()> check = nullptr; // after the run: what must be unchanged
  std::string prefix = "";               // run the tool under this (e.g. as another user)
};

std::ostream &
operator<<(std::ostream & os, const BadInput & b)
{
  return os << b.name;
}

void
WriteText(const std::string & name, const std::string & text)
{
  std::ofstream f(Out(name), std::ios::binary | std::ios::trunc);
  f << text;
}

std::string
Folder(const std::string & name)
{
  const std::string dir = Out(name);
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  return dir;
}

itk::Image<itk::RGBPixel<unsigned char>, 2>::Pointer
RGBSlice(unsigned int w, unsigned int h)
{
  return ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 2>(
    itk::Size<2>{ { w, h } }, [](const itk::Index<2> & i) {
      itk::RGBPixel<unsigned char> p;
      p.Set(static_cast<unsigned char>(10 * i[0]), static_cast<unsigned char>(7 * i[1]), 90);
      return p;
    });
}

void
SliceFolder(const std::string & name, const std::vector<std::pair<std::string, unsigned int>> & slices)
{
  const std::string dir = Folder(name);
  for (const auto & s : slices)
  {
    ColorVolumeTest::WriteImage(RGBSlice(s.second, 20).GetPointer(), dir + "/" + s.first);
  }
}

std::string
MetaHeader(const std::string & dims, const std::string & data, const std::string & extra = "")
{
  return "ObjectType = Image\nNDims = 3\nDimSize = " + dims +
         "\nElementNumberOfChannels = 3\nElementType = MET_UCHAR\n" + extra + "ElementDataFile = " + data + "\n";
}

const std::vector<BadInput> &
BadInputs()
{
  static const std::vector<BadInput> cases = {
    // Input files.
    { "NonexistentInput", nullptr, "render missing.mha -o cli_bad.png", 1, "input 'missing.mha' does not exist" },
    { "EmptyFile",
      [] { WriteText("cli_empty.png", ""); },
      "render cli_empty.png -o cli_bad.png",
      1,
      "cannot read 'cli_empty.png': the file is empty" },
    { "NotARegularFile",
      [] { std::system(("rm -f '" + Out("cli_fifo.mha") + "' && mkfifo '" + Out("cli_fifo.mha") + "'").c_str()); },
      "render cli_fifo.mha -o cli_bad.png",
      1,
      "input 'cli_fifo.mha' is not a regular file" },
    { "CorruptFile",
      [] { WriteText("cli_corrupt.mha", "this is not an image\n\x01\x02"); },
      "render cli_corrupt.mha -o cli_bad.png",
      1,
      "cannot read 'cli_corrupt.mha'" },
    { "CorruptPNG",
      [] { WriteText("cli_corrupt.png", std::string("\x89PNG\r\n\x1a\n", 8) + std::string(200, '\x55')); },
      "render cli_corrupt.png -o cli_bad.png",
      1,
      "cannot read 'cli_corrupt.png'" },
    { "TruncatedRawMetaImage",
      [] { WriteText("cli_trunc_raw.mha", MetaHeader("8 8 4", "LOCAL") + std::string(700, 'x')); },
      "render cli_trunc_raw.mha -o cli_bad.png",
      1,
      "cli_trunc_raw.mha': truncated, 700 of 768 bytes of pixel data" },
    { "TruncatedCompressedMetaImage",
      [] {
        ASSERT_EQ(RunColorvol("phantom -o cli_trunc.mha --size 16,16,4").code, 0);
        const std::string full = Slurp(Out("cli_trunc.mha"));
        ASSERT_GT(full.size(), 600u);
        WriteText("cli_trunc.mha", full.substr(0, full.size() - 500));
      },
      "render cli_trunc.mha -o cli_bad.png",
      1,
      "cli_trunc.mha': truncated, " },
    { "MissingDataFile",
      [] { WriteText("cli_nodata.mhd", MetaHeader("4 4 2", "cli_missing.raw")); },
      "render cli_nodata.mhd -o cli_bad.png",
      1,
      "data file 'cli_missing.raw' does not exist" },
    { "FormatStringInDataFilePattern", // found by colorvolOptionsFuzzer: MetaIO formats it, glibc aborts on %n
      [] { WriteText("cli_pattern.mhd", MetaHeader("4 4 2", "cli_slice%n%03d.raw 1 2 1")); },
      "render cli_pattern.mhd -o cli_bad.png",
      1,
      "ElementDataFile 'cli_slice%n%03d.raw 1 2 1' is not a printf pattern with one integer conversion" },
    { "OverlongWordInDataFilePattern", // found by colorvolOptionsFuzzer: MetaIO copies words into 80 bytes
      [] { WriteText("cli_long.mhd", MetaHeader("4 4 2", std::string(90, 'w') + "%03d.raw 1 2 1")); },
      "render cli_long.mhd -o cli_bad.png",
      1,
      "is not a file-series pattern MetaIO reads: words of 1 to 79 characters" },
    { "NegativeSizeInHeader",
      [] { WriteText("cli_negative.mha", MetaHeader("-4 4 4", "LOCAL") + std::string(192, 'x')); },
      "render cli_negative.mha -o cli_bad.png",
      1,
      "DimSize '-4 4 4' is not a list of sizes >= 1" },
    { "OverflowingSizeInHeader",
      [] { WriteText("cli_overflow.mha", MetaHeader("2000000 2000000 2000000", "LOCAL") + "xyz"); },
      "render cli_overflow.mha -o cli_bad.png",
      1,
      "its header claims 2000000x2000000x2000000 voxels of 3 components, an empty or overflowing" },
    { "UnreadableFile",
      [] {
        // Root reads any file: the tool then runs as nobody (setpriv), writing into a folder open to all.
        if (geteuid() == 0 && std::system("command -v setpriv > /dev/null") != 0)
        {
          GTEST_SKIP() << "running as root without setpriv";
        }
        ASSERT_EQ(RunColorvol("phantom -o cli_noread.mha --size 8,8,2").code, 0);
        std::system(("chmod 000 '" + Out("cli_noread.mha") + "'").c_str());
        Folder("cli_noread_out");
        std::system(("chmod 777 '" + Out("cli_noread_out") + "'").c_str());
      },
      "render cli_noread.mha -o cli_noread_out/x.png",
      1,
      "cannot read 'cli_noread.mha': permission denied",
      "cli_noread_out/x.png",
      nullptr,
      geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups" : "" },
    // Slice stacks.
    { "StackWithMixedSizes",
      [] {
        SliceFolder("cli_mixed_sizes", { { "s001.png", 24 }, { "s002.png", 24 }, { "s003.png", 20 } });
      },
      "render cli_mixed_sizes -o cli_bad.png",
      1,
      "s003.png' is 20x20, the first slice" },
    { "StackWithMixedChannels",
      [] {
        SliceFolder("cli_mixed_channels", { { "s001.png", 24 }, { "s003.png", 24 } });
        auto gray = ColorVolumeTest::MakeImage<unsigned char, 2>(
          itk::Size<2>{ { 24, 20 } }, [](const itk::Index<2> & i) { return static_cast<unsigned char>(i[0]); });
        ColorVolumeTest::WriteImage(gray.GetPointer(), Out("cli_mixed_channels/s002.png"));
      },
      "render cli_mixed_channels -o cli_bad.png",
      1,
      "s002.png' has 1 channels, the first slice" },
    { "StackWithANumberingGap",
      [] {
        SliceFolder("cli_gap", { { "s001.png", 24 }, { "s002.png", 24 }, { "s004.png", 24 } });
      },
      "render cli_gap -o cli_bad.png",
      1,
      "slice numbering has a gap: 'cli_gap/s002.png' is followed by 'cli_gap/s004.png'" },
    { "VolumeAmongSlices",
      [] {
        SliceFolder("cli_volume_in_stack", { { "s001.png", 16 } });
        std::system(("cp '" + PhantomFile() + "' '" + Out("cli_volume_in_stack/s002.mha") + "'").c_str());
      },
      "render 'cli_volume_in_stack/s*' -o cli_bad.png",
      1,
      "is a volume" },
    { "GlobMatchingNothing",
      nullptr,
      "render 'nomatch_*.png' -o cli_bad.png",
      1,
      "no slice files match 'nomatch_*.png'" },
    { "EmptyFolder",
      [] { Folder("cli_empty_folder"); },
      "render cli_empty_folder -o cli_bad.png",
      1,
      "no slice files match 'cli_empty_folder'" },
    // Outputs.
    { "OutputIsTheInput", nullptr, "render IN -o IN", 1, "is the input; refusing to overwrite it", "" },
    { "OutputIsAnInputSlice",
      [] {
        SliceFolder("cli_own_slice", { { "s001.png", 24 }, { "s002.png", 24 }, { "s003.png", 24 } });
      },
      "render cli_own_slice -o cli_own_slice/s002.png",
      1,
      "output 'cli_own_slice/s002.png' is one of the input's slices; refusing to overwrite it",
      "" },
    { "MissingOutputFolder",
      nullptr,
      "render IN -o /nonexistent-folder/x.png",
      1,
      "output folder '/nonexistent-folder' does not exist",
      "" },
    { "UnwritableOutputFolder",
      nullptr,
      "render IN -o /proc/cli_bad.png",
      1,
      "output folder '/proc' is not writable",
      "" },
    { "VolumeAsPNG",
      nullptr,
      "opacity IN -o cli_bad.png",
      1,
      "cannot write 'cli_bad.png': PNG holds 2-D images and this is a 3-D volume" },
    { "NoOutput", nullptr, "render IN", 2, "-o OUT is required", "" },
    // Sizes and parameters.
    { "VoxelCountOverflow", nullptr, "phantom -o cli_bad.mha --size 100000,100000,100000", 1, "voxels", "cli_bad.mha" },
    { "SizeNotANumber", nullptr, "phantom -o cli_bad.mha --size 10,x,3", 2, "--size expects", "cli_bad.mha" },
    { "SizeBeyond64Bits",
      nullptr,
      "phantom -o cli_bad.mha --size 3000000000,3000000000,3000000000",
      2,
      "--size expects three whole numbers in 1..100000",
      "cli_bad.mha" },
    { "ImageSizeZero", nullptr, "render IN -o cli_bad.png --size 0", 2, "--size expects" },
    { "UnknownOption", nullptr, "render IN -o cli_bad.png --frob", 2, "unknown option --frob" },
    { "UnknownCommand", nullptr, "frobnicate IN", 2, "unknown command 'frobnicate'", "" },
    { "UnknownTransferFunction", nullptr, "render IN -o cli_bad.png --tf bogus", 2, "--tf expects one of" },
    { "BadPhantomSize",
      nullptr,
      "render phantom:40x0x12 -o cli_bad.png",
      2,
      "phantom:WxHxD expects three whole numbers in 1..100000, got 'phantom:40x0x12'" },
    { "MemoryBudgetNotASize",
      nullptr,
      "render phantom:40x32x12 -o cli_bad.png --memory-budget 2Q",
      2,
      "--memory-budget expects a size in bytes with an optional K, M, G or T, such as 2G, got '2Q'" },
    { "BrickSizeNotAMultipleOfEight",
      nullptr,
      "render phantom:40x32x12 -o cli_bad.png --brick-size 20",
      2,
      "--brick-size expects a multiple of 8 in 8..4096, got '20'" },
    { "MemoryBudgetBelowOneBrick",
      nullptr,
      "render phantom:40x32x12 -o cli_bad.png --brick-size 64 --memory-budget 100K",
      1,
      "cannot hold one brick of 64^3 voxels" },
    { "PhantomSlicesOutside",
      nullptr,
      "opacity phantom:40x32x12 -o cli_bad.mha --slices 5-12",
      1,
      "outside the phantom's 12 slices" },
    { "NegativeExponent", nullptr, "render IN -o cli_bad.png --exponent -1", 2, "--exponent expects a number > 0" },
    { "NaNZoom",
      nullptr,
      "render IN -o cli_bad.png --zoom nan",
      2,
      "--zoom expects 1 comma-separated numbers, got 'nan'" },
    { "BadOnOff", nullptr, "render IN -o cli_bad.png --shading maybe", 2, "--shading expects on or off" },
    { "ZeroViewDirection",
      nullptr,
      "render IN -o cli_bad.png --view 0,0,0",
      1,
      "ColorVolumeRayCastImageFilter: ViewDirection must be a finite, non-zero vector" },
    { "ViewUpParallelToView",
      nullptr,
      "render IN -o cli_bad.png --view 0,0,1 --up 0,0,-3",
      1,
      "ViewUp must be finite, non-zero and not parallel" },
    { "SampleDistanceTooFine",
      nullptr,
      "render IN -o cli_bad.png --sample-distance 1e-9",
      1,
      "SampleDistance 1e-09 mm is more than 1024 samples per voxel" },
    { "BackwardSliceRange", nullptr, "render IN -o cli_bad.png --slices 5-2", 2, "--slices expects a range A-B" },
    { "RegionOutsideTheSlices", nullptr, "render IN -o cli_bad.png --region 40,30,20,20", 1, "is not inside" },
    { "CropMissingTheVolume",
      nullptr,
      "render IN -o cli_bad.png --crop 100,100,100,120,120,120",
      1,
      "does not overlap" },
  };
  return cases;
}

class colorvolBadInput : public ::testing::TestWithParam<BadInput>
{};

TEST_P(colorvolBadInput, ExitsWithOneLineAndWritesNothing)
{
  const BadInput & b = GetParam();
  if (b.make)
  {
    b.make();
    if (IsSkipped() || HasFatalFailure())
    {
      return;
    }
  }
  std::string args = b.args;
  const std::string in = "'" + PhantomFile() + "'";
  for (auto at = args.find("IN"); at != std::string::npos; at = args.find("IN", at + in.size()))
  {
    args.replace(at, 2, in);
  }
  ExpectFailure(args, b.code, b.message, b.noFile, b.prefix);
  if (b.check)
  {
    b.check();
  }
  if (args.find("cli_noread") != std::string::npos)
  {
    std::system(("chmod 644 '" + Out("cli_noread.mha") + "'").c_str());
  }
}

INSTANTIATE_TEST_SUITE_P(colorvol,
                         colorvolBadInput,
                         ::testing::ValuesIn(BadInputs()),
                         [](const ::testing::TestParamInfo<BadInput> & info) { return std::string(info.param.name); });

TEST(colorvol, EvenlySpacedSliceNumbersAreAStack)
{
  // Every 5th slice (as vhp-head) is a stack, not a gap: the negative control of StackWithANumberingGap.
  SliceFolder("cli_every_fifth", { { "s005.png", 24 }, { "s010.png", 24 }, { "s015.png", 24 } });
  const Result ok = RunColorvol("render cli_every_fifth -o cli_every_fifth.png --size 16 --quiet");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

namespace
{
/** Every file of \a dir (name and content), to see what a command changed. */
std::map<std::string, std::string>
FolderContents(const std::string & dir)
{
  std::map<std::string, std::string> files;
  const std::string listing = Out("cli_listing.txt");
  std::system(("ls -A '" + dir + "' > '" + listing + "'").c_str());
  std::istringstream names(Slurp(listing));
  std::string name;
  while (std::getline(names, name))
  {
    files[name] = Slurp(dir + "/" + name);
  }
  return files;
}
} // namespace

TEST(colorvol, AWriteFailingAtAnyPointLeavesThePreviousFilesByteIdentical)
{
  // For each format (detached headers .mhd and .nhdr, single files .mha, .nrrd, .png, .tif): a
  // first output, then a larger one over it that fails part-way, with the file-size limit
  // (ulimit -f) at several sizes, so that it strikes the data file, the header or the picture at
  // different points (the tool ignores SIGXFSZ: exit 1 and one line naming the file, never a
  // signal). After each failure the folder is byte-identical to before (the previous header still
  // names its complete data file; no temporary left). Detached headers also fail at the data file's
  // rename (a folder in the way). Negative control: some limits do fail, and without a limit the
  // write replaces the files, leaving one header naming one complete data file, the old one gone.
  for (const std::string ext : { ".mhd", ".nhdr", ".mha", ".nrrd", ".png", ".tif" })
  {
    const bool picture = ext == ".png" || ext == ".tif";
    const std::string dir = Out("cli_atomic");
    std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
    const std::string name = "cli_atomic/keep" + ext;
    const auto command = [&](bool large) {
      return picture ? "render '" + PhantomFile() + "' -o " + name + " --quiet --size " + (large ? "400" : "24")
                     : "phantom -o " + name + " --size " + (large ? "96,96,24" : "8,8,4");
    };
    const Result first = RunColorvol(command(false));
    ASSERT_EQ(first.code, 0) << ext << ": " << first.err;
    const auto before = FolderContents(dir);
    ASSERT_EQ(before.size(), itk::AtomicWriteDetail::IsDetachedHeader(ext) ? 2u : 1u) << ext;
    int failures = 0;
    for (const int blocks : { 1, 8, 40, 120 })
    {
      const Result r = RunColorvol(command(true), "ulimit -f " + std::to_string(blocks) + ";");
      if (r.code == 0)
      {
        continue; // the limit was above what this format writes
      }
      ++failures;
      EXPECT_EQ(r.code, 1) << ext << ", limit " << blocks << ": " << r.err;
      EXPECT_NE(r.err.find("cannot write '" + name + "'"), std::string::npos) << ext << ": " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << ext << ": one line, got " << r.err;
      EXPECT_TRUE(FolderContents(dir) == before) << ext << ", limit " << blocks << ": the folder changed";
    }
    EXPECT_GE(failures, 2) << ext << ": the limits did not make the write fail";
    if (itk::AtomicWriteDetail::IsDetachedHeader(ext))
    {
      // The data file's rename fails: the name it would take is a folder.
      std::string data;
      size_t start = 0, length = 0;
      ASSERT_TRUE(itk::AtomicWriteDetail::FindDataFileName(before.at("keep" + ext), start, length)) << ext;
      data = before.at("keep" + ext).substr(start, length);
      EXPECT_EQ(data.rfind("keep.", 0), 0u) << ext << ": the header names " << data;
      EXPECT_EQ(data.find("partial"), std::string::npos) << ext << ": the header names " << data;
      const std::string other = "keep.1" + data.substr(4);
      std::system(("mkdir '" + dir + "/" + other + "'").c_str());
      const Result r = RunColorvol(command(true));
      EXPECT_EQ(r.code, 1) << ext << ": " << r.err;
      std::system(("rmdir '" + dir + "/" + other + "'").c_str());
      EXPECT_TRUE(FolderContents(dir) == before) << ext << ": the folder changed after a failed rename";
    }
    const Result ok = RunColorvol(command(true));
    ASSERT_EQ(ok.code, 0) << ext << ": " << ok.err;
    const auto after = FolderContents(dir);
    EXPECT_EQ(after.size(), before.size()) << ext << ": the previous data file was not removed";
    EXPECT_FALSE(after.at("keep" + ext) == before.at("keep" + ext)) << ext;
    if (!picture)
    {
      const auto volume = ColorVolumeTest::ReadImage<itk::Image<itk::RGBPixel<unsigned char>, 3>>(Out(name));
      EXPECT_EQ(volume->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 96, 96, 24 } })) << ext;
    }
  }
}

TEST(colorvol, AKilledRunLeavesThePreviousOutputAndNoPartialFile)
{
  // SIGTERM part-way (computing, writing the temporary file or reading it back): the previous
  // output is unchanged and the handler removes the temporary file. Killed runs end by the signal.
  // A signal that arrives after the rename, in the moment before the process exits, ends it by the
  // signal too, with the complete new file in place: a killed run leaves the previous output or the
  // complete new one (the phantom is deterministic), never anything else.
  const std::string dir = Out("cli_killed");
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  ASSERT_EQ(RunColorvol("phantom -o cli_killed/complete.mha --size 320,320,120").code, 0);
  const std::string complete = Slurp(Out("cli_killed/complete.mha"));
  ASSERT_EQ(RunColorvol("phantom -o cli_killed/keep.mha --size 8,8,4").code, 0);
  const std::string before = Slurp(Out("cli_killed/keep.mha"));
  ASSERT_FALSE(complete == before);
  int killed = 0;
  for (const char * delay : { "0.05", "0.3", "1", "2" })
  {
    const std::string cmd = "cd '" + ColorVolumeTest::OutputDir() + "' && { '" + COLORVOL_CLI +
                            "' phantom -o cli_killed/keep.mha --size 320,320,120 > /dev/null 2>&1 & pid=$!; sleep " +
                            delay + "; kill -TERM $pid 2>/dev/null; wait $pid; }";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::system(("ls -a '" + dir + "' > '" + Out("cli_killed_listing.txt") + "'").c_str());
    EXPECT_EQ(Slurp(Out("cli_killed_listing.txt")).find("partial"), std::string::npos) << "after " << delay << " s";
    if (r.code == 128 + SIGTERM)
    {
      const std::string after = Slurp(Out("cli_killed/keep.mha"));
      if (after == before)
      {
        ++killed; // killed before the rename
      }
      else
      {
        EXPECT_TRUE(after == complete) << "keep.mha changed by a killed run and is not the complete new file";
        break; // killed after the rename: the previous output is gone, so later delays test nothing
      }
    }
    else
    {
      EXPECT_EQ(r.code, 0) << r.err; // finished before the signal: the new file replaced the old one
      EXPECT_TRUE(Slurp(Out("cli_killed/keep.mha")) == complete);
      break;
    }
  }
  EXPECT_GT(killed, 0) << "no run was killed before it finished";
}

TEST(colorvol, RankTransferFunctionsOnThePhantom)
{
  const Result r = RunColorvol("rank-tf --size 64,64,12 --csv cli_rank.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("transfer function  precision  recall     F1"), std::string::npos) << r.out;
  const std::string csv = Slurp(Out("cli_rank.csv"));
  std::stringstream ss(csv);
  std::string line;
  std::getline(ss, line);
  EXPECT_EQ(line, "transfer_function,precision,recall,f1,threshold,contrast");
  std::map<std::string, double> f1;
  while (std::getline(ss, line))
  {
    std::stringstream ls(line);
    std::string name, value;
    std::getline(ls, name, ',');
    for (int k = 0; k < 3; ++k)
    {
      std::getline(ls, value, ',');
    }
    f1[name] = std::stod(value);
    EXPECT_GE(f1[name], 0.0);
    EXPECT_LE(f1[name], 1.0);
  }
  EXPECT_EQ(f1.size(), 11u);
  // Gradient magnitudes find the phantom's tissue boundaries; a single color component does not.
  EXPECT_GT(f1["luv-grad"], 0.8);
  EXPECT_GT(f1["rgb-grad"], 0.8);
  EXPECT_LT(f1["L"], 0.6);
  EXPECT_LT(f1["u"], 0.6);
  // Bad input: labels on another grid.
  ASSERT_EQ(RunColorvol("phantom -o cli_rank_in.mha --labels cli_rank_labels.mha --size 16,16,4").code, 0);
  ASSERT_EQ(RunColorvol("phantom -o cli_rank_other.mha --labels cli_rank_other_labels.mha --size 16,12,4").code, 0);
  ExpectFailure("rank-tf cli_rank_in.mha --labels cli_rank_other_labels.mha", 1, "--labels size [16, 12, 4] differs");
  ExpectFailure("rank-tf cli_rank_in.mha", 2, "expects IN --labels L.mha");
}

TEST(colorvol, FiguresWritesEveryFileItsIndexNames)
{
  const std::string in = PhantomFile();
  const Result r = RunColorvol("figures '" + in + "' -o cli_figures --background blue --size 32");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = Slurp(Out("cli_figures/index.html"));
  size_t count = 0;
  for (size_t pos = html.find("src=\""); pos != std::string::npos; pos = html.find("src=\"", pos + 1))
  {
    const size_t end = html.find('"', pos + 5);
    const std::string file = html.substr(pos + 5, end - pos - 5);
    EXPECT_TRUE(ColorVolumeTest::FileExists(Out("cli_figures/" + file))) << file;
    ++count;
  }
  EXPECT_EQ(count, 28u); // slice, 11 opacities, 4 composites, 12 renderings
  for (const char * name :
       { "Fig. 2c", "Fig. 6b", "Fig. 7", "Fig. 8b", "Fig. 9e", "Fig. 10d", "Fig. 11c", "exponent 1.2" })
  {
    EXPECT_NE(html.find(name), std::string::npos) << name;
  }
  ExpectFailure("figures '" + in + "' -o cli_figures --slice 99", 1, "--slice 99 is outside the volume's 12 slices");
}

// --background medium finds the embedding medium and says so in one line: the real half-slice's
// gel becomes transparent (a gel box by eye: every voxel 0; a fat box: none), the orbit crop has
// no medium, so its opacity is --background none's bit for bit; sample:X,Y,W,H fits the box.
TEST(colorvol, BackgroundMediumFindsTheGelOrSaysThereIsNone)
{
  COLORVOL_REQUIRE_DATA(gel, "vhf-gel/avf1432a_left.png");
  const Result r = RunColorvol("opacity '" + gel + "' -o cli_gel_medium.mha --tf L --background medium");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("colorvol: --background medium: medium "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("inside a dark frame"), std::string::npos) << r.err;
  const auto opacity = ColorVolumeTest::ReadImage<itk::Image<float, 3>>(Out("cli_gel_medium.mha"));
  const auto zeros = [&opacity](long x0, long y0, long w, long h) {
    size_t n = 0;
    for (long y = y0; y < y0 + h; ++y)
    {
      for (long x = x0; x < x0 + w; ++x)
      {
        n += opacity->GetPixel({ { x, y, 0 } }) == 0.0f ? 1 : 0;
      }
    }
    return double(n) / double(w * h);
  };
  EXPECT_GE(zeros(400, 700, 100, 100), 0.99); // bright gel
  EXPECT_LE(zeros(600, 600, 60, 80), 0.01);   // fat
  const Result quiet =
    RunColorvol("opacity '" + gel + "' -o cli_gel_sample.mha --tf L --background sample:400,700,100,100 --quiet");
  ASSERT_EQ(quiet.code, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find("--background"), std::string::npos) << quiet.err;

  COLORVOL_REQUIRE_DATA(orbit, "vhf-orbit/VHFColor.mhd");
  const Result none = RunColorvol("opacity '" + orbit + "' -o cli_orbit_medium.mha --tf luv-dot18 --background medium");
  ASSERT_EQ(none.code, 0) << none.err;
  EXPECT_NE(none.err.find("--background medium: no medium"), std::string::npos) << none.err;
  ASSERT_EQ(RunColorvol("opacity '" + orbit + "' -o cli_orbit_none.mha --tf luv-dot18 --background none").code, 0);
  using Float3 = itk::Image<float, 3>;
  EXPECT_TRUE(
    ColorVolumeTest::BitIdentical(ColorVolumeTest::ReadImage<Float3>(Out("cli_orbit_medium.mha")).GetPointer(),
                                  ColorVolumeTest::ReadImage<Float3>(Out("cli_orbit_none.mha")).GetPointer()));
  // The default is --background medium: the orbit crop is unchanged by it.
  ASSERT_EQ(RunColorvol("opacity '" + orbit + "' -o cli_orbit_default.mha --tf luv-dot18 --quiet").code, 0);
  EXPECT_TRUE(
    ColorVolumeTest::BitIdentical(ColorVolumeTest::ReadImage<Float3>(Out("cli_orbit_default.mha")).GetPointer(),
                                  ColorVolumeTest::ReadImage<Float3>(Out("cli_orbit_none.mha")).GetPointer()));
  // Negative control: the border's mean color (--background auto) suppresses part of the orbit.
  ASSERT_EQ(RunColorvol("opacity '" + orbit + "' -o cli_orbit_auto.mha --tf luv-dot18 --background auto --quiet").code,
            0);
  EXPECT_FALSE(
    ColorVolumeTest::BitIdentical(ColorVolumeTest::ReadImage<Float3>(Out("cli_orbit_auto.mha")).GetPointer(),
                                  ColorVolumeTest::ReadImage<Float3>(Out("cli_orbit_none.mha")).GetPointer()));
  ExpectFailure(
    "opacity '" + gel + "' -o cli_gel_bad.mha --background sample:1000,700,100,100", 1, "not inside the slices");
  ExpectFailure("opacity '" + gel + "' -o cli_gel_bad.mha --background sample:1,2,3", 2, "--background sample:");
}

// A stack of one body is cut the same way: five copies of the real half-slice as a slice folder
// find the one slice's medium (the same line), and every slice's opacity is the one slice's.
TEST(colorvol, BackgroundMediumOfAStackIsTheSameForEverySlice)
{
  COLORVOL_REQUIRE_DATA(gel, "vhf-gel/avf1432a_left.png");
  const std::string folder = Out("cli_gel_stack");
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  for (int i = 1; i <= 5; ++i)
  {
    std::filesystem::copy_file(gel, folder + "/gel00" + std::to_string(i) + ".png");
  }
  const Result one = RunColorvol("opacity '" + gel + "' -o cli_gel_one.mha --tf luv-grad --background medium");
  const Result stack = RunColorvol("opacity '" + folder + "' -o cli_gel_stack.mha --tf luv-grad --background medium");
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(stack.code, 0) << stack.err;
  const auto line = [](const std::string & err) {
    const size_t at = err.find("colorvol: --background medium: ");
    return at == std::string::npos ? std::string() : err.substr(at, err.find('\n', at) - at);
  };
  ASSERT_FALSE(line(one.err).empty()) << one.err;
  EXPECT_EQ(line(stack.err), line(one.err));
  using Float3 = itk::Image<float, 3>;
  const auto a = ColorVolumeTest::ReadImage<Float3>(Out("cli_gel_one.mha"));
  const auto b = ColorVolumeTest::ReadImage<Float3>(Out("cli_gel_stack.mha"));
  ASSERT_EQ(b->GetLargestPossibleRegion().GetSize(2), 5u);
  // The middle slice: the L*u*v* gradient magnitude has no z part in either (copies above and
  // below, the one slice's neighbours clamped to itself), so only the medium could differ.
  size_t differ = 0;
  for (long y = 0; y < 1216; ++y)
  {
    for (long x = 0; x < 1024; ++x)
    {
      differ += a->GetPixel({ { x, y, 0 } }) != b->GetPixel({ { x, y, 2 } }) ? 1 : 0;
    }
  }
  EXPECT_EQ(differ, 0u);
  // Negative control: the stack without suppression differs from it in the gel.
  ASSERT_EQ(RunColorvol("opacity '" + folder + "' -o cli_gel_none.mha --tf luv-grad --background none --quiet").code,
            0);
  const auto c = ColorVolumeTest::ReadImage<Float3>(Out("cli_gel_none.mha"));
  size_t unsuppressed = 0;
  for (long y = 700; y < 800; ++y)
  {
    for (long x = 400; x < 500; ++x)
    {
      unsuppressed += c->GetPixel({ { x, y, 2 } }) != b->GetPixel({ { x, y, 2 } }) ? 1 : 0;
    }
  }
  EXPECT_GT(unsuppressed, 5000u);
}

// The specimen of the real half-slice, by default: the gel, the frame, the card and the markers
// lose their opacity and the tissue keeps it, measured against the reference mask made once
// without the toolkit (Testing/Data/make_avf1432a_left_specimen.py); the same on every slice of a
// stack of copies; --region auto boxes the specimen; --mask writes it.
TEST(colorvol, SpecimenOfTheRealHalfSliceAndOfItsStack)
{
  COLORVOL_REQUIRE_DATA(gel, "vhf-gel/avf1432a_left.png");
  using Float3 = itk::Image<float, 3>;
  using Mask3 = itk::Image<unsigned char, 3>;
  const auto reference = ColorVolumeTest::ReadImage<itk::Image<unsigned char, 2>>(ColorVolumeTest::BaselineDir() +
                                                                                  "/avf1432a_left_specimen.png");
  // The shares of the reference's non-specimen pixels with opacity and of its specimen without.
  const auto shares = [&](const Float3 * opacity, long z, long x0 = 0, long y0 = 0) {
    size_t gel = 0, left = 0, tissue = 0, lost = 0;
    for (long y = 0; y < 1216; ++y)
    {
      for (long x = 0; x < 1024; ++x)
      {
        const bool inside = x >= x0 && y >= y0 && x - x0 < long(opacity->GetLargestPossibleRegion().GetSize(0)) &&
                            y - y0 < long(opacity->GetLargestPossibleRegion().GetSize(1));
        const bool opaque = inside && opacity->GetPixel({ { x - x0, y - y0, z } }) > 0.0f;
        if (reference->GetPixel({ { x, y } }))
        {
          ++tissue;
          lost += opaque ? 0 : 1;
        }
        else
        {
          ++gel;
          left += opaque ? 1 : 0;
        }
      }
    }
    return std::make_pair(double(left) / double(gel), double(lost) / double(tissue));
  };
  ASSERT_EQ(RunColorvol("opacity '" + gel + "' -o cli_specimen.mha --tf L --mask cli_specimen_mask.mha --quiet").code,
            0);
  const auto one = shares(ColorVolumeTest::ReadImage<Float3>(Out("cli_specimen.mha")), 0);
  EXPECT_LE(one.first, 0.01) << "gel left with opacity";
  EXPECT_LE(one.second, 0.01) << "tissue lost";
  const auto mask = ColorVolumeTest::ReadImage<Mask3>(Out("cli_specimen_mask.mha"));
  size_t agree = 0;
  for (long y = 0; y < 1216; ++y)
  {
    for (long x = 0; x < 1024; ++x)
    {
      agree += (mask->GetPixel({ { x, y, 0 } }) != 0) == (reference->GetPixel({ { x, y } }) != 0) ? 1 : 0;
    }
  }
  EXPECT_GE(double(agree) / (1024.0 * 1216.0), 0.995);
  // Negative control: without the specimen, the medium's colors alone leave the frame, the card
  // and the markers opaque.
  ASSERT_EQ(RunColorvol("opacity '" + gel + "' -o cli_specimen_off.mha --tf L --specimen off --quiet").code, 0);
  EXPECT_GE(shares(ColorVolumeTest::ReadImage<Float3>(Out("cli_specimen_off.mha")), 0).first, 0.05);

  // A stack of five copies: every slice cut as the one slice.
  const std::string folder = Out("cli_specimen_stack");
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  for (int i = 1; i <= 5; ++i)
  {
    std::filesystem::copy_file(gel, folder + "/gel00" + std::to_string(i) + ".png");
  }
  ASSERT_EQ(RunColorvol("opacity '" + folder + "' -o cli_specimen_stack.mha --tf L --mask cli_specimen_stack_mask.mha" +
                        " --quiet")
              .code,
            0);
  const auto stackOpacity = ColorVolumeTest::ReadImage<Float3>(Out("cli_specimen_stack.mha"));
  const auto stackMask = ColorVolumeTest::ReadImage<Mask3>(Out("cli_specimen_stack_mask.mha"));
  for (long z = 0; z < 5; ++z)
  {
    const auto s = shares(stackOpacity, z);
    EXPECT_LE(s.first, 0.01) << "slice " << z;
    EXPECT_LE(s.second, 0.01) << "slice " << z;
    size_t differ = 0;
    for (long y = 0; y < 1216; ++y)
    {
      for (long x = 0; x < 1024; ++x)
      {
        differ += stackMask->GetPixel({ { x, y, z } }) != mask->GetPixel({ { x, y, 0 } }) ? 1 : 0;
      }
    }
    EXPECT_EQ(differ, 0u) << "slice " << z;
  }

  // --region auto: the box around the specimen (the reference's, x 283-1023, y 120-828, and a
  // margin), not the frame's.
  ASSERT_EQ(RunColorvol("opacity '" + gel + "' -o cli_specimen_box.mha --tf L --region auto --quiet").code, 0);
  const auto box = ColorVolumeTest::ReadImage<Float3>(Out("cli_specimen_box.mha"));
  const auto & region = box->GetLargestPossibleRegion();
  const double x0 = std::round(box->GetOrigin()[0] / box->GetSpacing()[0]);
  const double y0 = std::round(box->GetOrigin()[1] / box->GetSpacing()[1]);
  EXPECT_LE(x0, 283.0);
  EXPECT_GE(x0, 283.0 - 10.0);
  EXPECT_LE(y0, 120.0);
  EXPECT_GE(y0, 120.0 - 10.0);
  EXPECT_GE(x0 + double(region.GetSize(0)) - 1.0, 1023.0);
  EXPECT_GE(y0 + double(region.GetSize(1)) - 1.0, 828.0);
  EXPECT_LE(y0 + double(region.GetSize(1)) - 1.0, 828.0 + 10.0);
  const auto boxed = shares(box, 0, long(x0), long(y0));
  EXPECT_LE(boxed.first, 0.01);
  EXPECT_LE(boxed.second, 0.01);

  ExpectFailure("opacity '" + gel + "' -o cli_bad.mha --mask cli_bad_mask.mha --background white",
                2,
                "--mask needs --background medium");
  ExpectFailure("opacity '" + gel + "' -o cli_bad.mha --mask cli_bad_mask.png", 1, "PNG holds 2-D images");
  ExpectFailure("opacity '" + gel + "' -o cli_bad.mha --specimen maybe", 2, "--specimen expects auto, on or off");
}

// The head stack (its background replaced by white, gel inside the head) under the default
// (--background medium, the specimen): the white is found, and the specimen removes only specks
// of JPEG noise outside the head: the opacity is the white medium's alone (--specimen off) but
// for at most 0.1% of its opaque voxels, each of them outside the head.
TEST(colorvol, HeadStackIsUnchangedByTheDefault)
{
  COLORVOL_REQUIRE_DATA(folder, "vhp-head");
  ASSERT_EQ(
    RunColorvol("opacity '" + folder + "' -o cli_head_default.mha --tf luv-grad --spacing 1.32,1.32,5 --quiet").code,
    0);
  ASSERT_EQ(RunColorvol("opacity '" + folder +
                        "' -o cli_head_white.mha --tf luv-grad --spacing 1.32,1.32,5 --background medium --specimen off"
                        " --quiet")
              .code,
            0);
  using Float3 = itk::Image<float, 3>;
  const auto a = ColorVolumeTest::ReadImage<Float3>(Out("cli_head_default.mha"));
  const auto b = ColorVolumeTest::ReadImage<Float3>(Out("cli_head_white.mha"));
  const auto size = a->GetLargestPossibleRegion().GetSize();
  size_t opaque = 0, removed = 0, changed = 0, outside = 0;
  for (itk::ImageRegionConstIteratorWithIndex<Float3> it(b, b->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const float d = a->GetPixel(it.GetIndex());
    opaque += it.Get() > 0.0f ? 1 : 0;
    if (d == it.Get())
    {
      continue;
    }
    ++changed;
    removed += d == 0.0f ? 1 : 0;
    // Outside the head: beyond the default's opaque span on the voxel's row,
    const auto i = it.GetIndex();
    long first = -1, last = -1;
    for (long x = 0; x < long(size[0]); ++x)
    {
      if (a->GetPixel({ { x, i[1], i[2] } }) > 0.0f)
      {
        first = first < 0 ? x : first;
        last = x;
      }
    }
    // or a speck on its outline: next to a voxel transparent either way.
    bool outline = false;
    for (long dy = -1; dy <= 1; ++dy)
    {
      for (long dx = -1; dx <= 1; ++dx)
      {
        const itk::Index<3> n{ { i[0] + dx, i[1] + dy, i[2] } };
        outline = outline || (b->GetLargestPossibleRegion().IsInside(n) && b->GetPixel(n) == 0.0f);
      }
    }
    outside += first < 0 || i[0] < first || i[0] > last || outline ? 1 : 0;
  }
  ASSERT_GT(opaque, 100000u);
  EXPECT_EQ(removed, changed) << "the default only removes";
  EXPECT_EQ(outside, changed) << "every voxel removed lies outside the head";
  EXPECT_LE(double(changed), 0.001 * double(opaque));
  EXPECT_GT(changed, 0u) << "the specks outside the head are there to remove (the comparison can fail)";
}

// The specimen mask is held whole (1 byte per voxel): a volume read brick by brick gets it under
// --specimen auto only within an eighth of the memory budget (and says so when it does not), and
// --specimen on refuses one over half of the budget. On the phantom (a body in its medium, nothing
// else) the mask changes no pixel, in bricks too.
TEST(colorvol, SpecimenMaskOfAVolumeReadBrickByBrickWithinTheBudget)
{
  const Result skipped =
    RunColorvol("render phantom:256x256x64 -o cli_specimen_auto.png --size 64 --memory-budget 16M --tf luv-dot18");
  ASSERT_EQ(skipped.code, 0) << skipped.err;
  EXPECT_NE(skipped.err.find("no specimen mask: it would hold 4.0 MiB"), std::string::npos) << skipped.err;
  const Result forced = RunColorvol(
    "render phantom:256x256x64 -o cli_specimen_on.png --size 64 --memory-budget 16M --tf luv-dot18 --specimen on");
  ASSERT_EQ(forced.code, 0) << forced.err;
  EXPECT_NE(forced.err.find("the specimen 4"), std::string::npos) << forced.err;
  EXPECT_NE(forced.err.find("bricks of"), std::string::npos) << "rendered in bricks: " << forced.err;
  const auto a = ReadAllWithOpenImageIO(Out("cli_specimen_auto.png"), false);
  const auto b = ReadAllWithOpenImageIO(Out("cli_specimen_on.png"), false);
  ASSERT_EQ(a.size(), 64u * 64u * 4u);
  EXPECT_EQ(a, b);
  size_t opaque = 0;
  for (size_t i = 3; i < a.size(); i += 4)
  {
    opaque += a[i] > 0.0f ? 1 : 0;
  }
  EXPECT_GT(opaque, 500u) << "the body is rendered";
  ExpectFailure("render phantom:256x256x64 -o cli_bad.png --size 64 --memory-budget 6M --specimen on",
                1,
                "does not fit half of the memory budget");
}
