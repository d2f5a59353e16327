/*=========================================================================
 *
 *  Regression renderings of the Visible Human head stack (../shared/data/vhp-head, 29 JPEG slices,
 *  1.32 x 1.32 x 5 mm, white background made transparent): L*u*v* gradient magnitude (eq. 15) and
 *  eq. 18 opacity, side and top views, with and without a cut-away (paper Fig. 10/11 style).
 *  Compared channel by channel with OpenImageIO (ITK's comparison reads RGB as luminance), each
 *  with negative controls that must fail.
 *
 *  COLORVOL_REGENERATE_BASELINES=1 writes new baselines into Testing/Data/Baseline (look at them).
 *
 *=========================================================================*/
#include "ColorVolumeRendering.h"

#include "ColorVolumeImageCompare.h"
#include "ColorVolumeTestHelpers.h"

namespace
{
namespace R = ColorVolumeRendering;
constexpr unsigned int RenderSize = 256;
constexpr double Tolerance = 2.0 / 255.0; // per channel

bool
Regenerating()
{
  const char * env = std::getenv("COLORVOL_REGENERATE_BASELINES");
  return env != nullptr && std::string(env) == "1";
}
} // namespace

TEST(ColorVolumeRenderRegression, VisibleHumanHead)
{
  COLORVOL_REQUIRE_DATA(folder, "vhp-head");
  auto stack = R::ReadHeadStack(folder);
  auto head = R::Extract(stack, R::ForegroundRegion(stack));
  // The head, not the frame: about 130 x 170 of the 512 x 304 pixels of a slice.
  EXPECT_LT(head->GetLargestPossibleRegion().GetSize(0), 250u);
  EXPECT_EQ(head->GetLargestPossibleRegion().GetSize(2), 29u);

  std::string firstBaseline, firstActual;
  for (const auto kind : { R::OpacityKind::LuvGradientMagnitude, R::OpacityKind::LuvDotEq18 })
  {
    const auto opacity = R::Opacity(head, kind, 1.0 / 40.0, 1.0);
    for (const bool top : { false, true })
    {
      for (const bool cut : { false, true })
      {
        const std::string name =
          std::string("head_") + R::Name(kind) + (top ? "_top" : "_side") + (cut ? "_cut" : "") + ".png";
        const auto image = R::Render(head, opacity, top, cut, RenderSize);
        const std::string actual = ColorVolumeTest::OutputDir() + "/" + name;
        const std::string baseline = ColorVolumeTest::BaselineDir() + "/" + name;
        ColorVolumeTest::WriteImage(image.GetPointer(), actual);
        // Transparent background, an opaque head in the middle.
        const auto size = image->GetLargestPossibleRegion().GetSize();
        EXPECT_EQ(image->GetPixel({ { 0, 0 } })[3], 0) << name;
        EXPECT_GT(image->GetPixel({ { itk::IndexValueType(size[0] / 2), itk::IndexValueType(size[1] / 2) } })[3], 200)
          << name;
        if (Regenerating())
        {
          ColorVolumeTest::WriteImage(image.GetPointer(), baseline);
          continue;
        }
        const auto result = ColorVolumeTest::CompareChannels(baseline, actual, Tolerance);
        EXPECT_TRUE(result.ok) << name << ": " << result.error << " " << result.failures
                               << " channel values beyond tolerance, max " << result.maxError;
        if (firstBaseline.empty())
        {
          firstBaseline = baseline;
          firstActual = actual;
        }
      }
    }
  }
  if (Regenerating())
  {
    GTEST_SKIP() << "baselines regenerated";
  }

  // Negative controls: a sharper transfer function (exponent 1.2, Fig. 11a) and a one-pixel change.
  const auto sharper =
    R::Render(head, R::Opacity(head, R::OpacityKind::LuvGradientMagnitude, 1.0 / 40.0, 1.2), false, false, RenderSize);
  const std::string sharperPath = ColorVolumeTest::OutputDir() + "/head_control_exponent12.png";
  ColorVolumeTest::WriteImage(sharper.GetPointer(), sharperPath);
  const auto control = ColorVolumeTest::CompareChannels(firstBaseline, sharperPath, Tolerance);
  EXPECT_FALSE(control.ok) << "exponent 1.2 passed as exponent 1.0";
  EXPECT_GT(control.failures, 100u);

  auto perturbed = ColorVolumeTest::ReadImage<R::RenderImage>(firstActual);
  auto pixel = perturbed->GetPixel({ { 128, 128 } });
  pixel[2] = static_cast<unsigned char>(pixel[2] > 127 ? pixel[2] - 3 : pixel[2] + 3);
  perturbed->SetPixel({ { 128, 128 } }, pixel);
  const std::string perturbedPath = ColorVolumeTest::OutputDir() + "/head_control_onepixel.png";
  ColorVolumeTest::WriteImage(perturbed.GetPointer(), perturbedPath);
  const auto one = ColorVolumeTest::CompareChannels(firstBaseline, perturbedPath, Tolerance);
  EXPECT_FALSE(one.ok);
  EXPECT_EQ(one.failures, 1u);
}
