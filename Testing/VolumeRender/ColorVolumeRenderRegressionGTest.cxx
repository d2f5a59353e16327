/*=========================================================================
 *
 *  Regression renderings of the Visible Human head stack (../shared/data/vhp-head, 29 JPEG slices,
 *  1.32 x 1.32 x 5 mm, white background made transparent): L*u*v* gradient magnitude (eq. 15) and
 *  eq. 18 opacity, side and top views, with and without a cut-away (paper Fig. 10/11 style).
 *  Compared channel by channel (ColorImageFileComparison; ITK's comparison reads RGB as
 *  luminance), each with negative controls that must fail.
 *
 *  COLORVOL_REGENERATE_BASELINES=1 writes new baselines into Testing/Data/Baseline (look at them).
 *
 *=========================================================================*/
#include "itkColorImageFileComparison.h"
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkPhotographicOpacityImageFilter.h"
#include "itkStraightAlphaImageFilter.h"

#include "ColorVolumeHeadStack.h"
#include "ColorVolumeTestHelpers.h"

namespace
{
using RGBImage = ColorVolumeTest::HeadImage;
using FloatImage = itk::Image<float, 3>;
using RenderImage = itk::Image<itk::RGBAPixel<unsigned char>, 2>;
using TF = itk::PhotographicTransferFunctionEnums::TransferFunction;
constexpr unsigned int RenderSize = 256;
constexpr double Tolerance = 2.0 / 255.0; // per channel

bool
Regenerating()
{
  const char * env = std::getenv("COLORVOL_REGENERATE_BASELINES");
  return env != nullptr && std::string(env) == "1";
}

/** The head's opacity: \a tf at scale 1/40 and \a exponent, the white background transparent. */
FloatImage::Pointer
Opacity(const RGBImage * head, TF tf, double exponent)
{
  auto opacity = itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>::New();
  opacity->SetInput(head);
  opacity->SetTransferFunction(tf);
  opacity->SetScale(1.0 / 40.0);
  opacity->SetExponent(exponent);
  opacity->SuppressBackgroundOn();
  opacity->Update();
  return opacity->GetOutput();
}

/** From the patient's left or the top, optionally cut away through the middle: the caster's float
 * premultiplied RGBA as a PNG holds it, straight 8-bit color (as ColorVolumeRenderExample and
 * colorvol render write it). */
RenderImage::Pointer
Render(const RGBImage * head, const FloatImage * opacity, bool top, bool cut)
{
  using Caster = itk::ColorVolumeRayCastImageFilter<RGBImage, FloatImage, itk::Image<itk::RGBAPixel<float>, 2>>;
  auto caster = Caster::New();
  caster->SetColorImage(head);
  caster->SetOpacityImage(opacity);
  caster->SetView(top ? Caster::ViewEnum::Superior : Caster::ViewEnum::Left);
  caster->SetOutputSize({ { RenderSize, RenderSize } });
  caster->SetCutAway(cut);
  auto straight = itk::StraightAlphaImageFilter<Caster::OutputImageType, RenderImage>::New();
  straight->SetInput(caster->GetOutput());
  straight->Update();
  return straight->GetOutput();
}

/** \a test against \a baseline within the tolerance. */
itk::ColorImageFileComparison::Pointer
Compare(const std::string & baseline, const std::string & test)
{
  auto comparison = itk::ColorImageFileComparison::New();
  comparison->SetBaselineFileName(baseline);
  comparison->SetTestFileName(test);
  comparison->SetTolerance(Tolerance);
  comparison->Compare();
  return comparison;
}
} // namespace

TEST(ColorVolumeRenderRegression, VisibleHumanHead)
{
  COLORVOL_REQUIRE_DATA(folder, "vhp-head");
  const auto head = ColorVolumeTest::ReadHead(folder);
  // The head, not the frame: about 130 x 170 of the 512 x 304 pixels of a slice.
  EXPECT_LT(head->GetLargestPossibleRegion().GetSize(0), 250u);
  EXPECT_EQ(head->GetLargestPossibleRegion().GetSize(2), 29u);

  std::string firstBaseline, firstActual;
  for (const TF tf : { TF::LuvGradient, TF::LuvDot18 })
  {
    const auto opacity = Opacity(head, tf, 1.0);
    for (const bool top : { false, true })
    {
      for (const bool cut : { false, true })
      {
        const std::string name = std::string("head_") + (tf == TF::LuvGradient ? "luv_gradient" : "luv_dot_eq18") +
                                 (top ? "_top" : "_side") + (cut ? "_cut" : "") + ".png";
        const auto image = Render(head, opacity, top, cut);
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
        const auto result = Compare(baseline, actual);
        EXPECT_TRUE(result->IsEqual()) << name << ": " << result->GetSummary();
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
  const auto sharper = Render(head, Opacity(head, TF::LuvGradient, 1.2), false, false);
  const std::string sharperPath = ColorVolumeTest::OutputDir() + "/head_control_exponent12.png";
  ColorVolumeTest::WriteImage(sharper.GetPointer(), sharperPath);
  const auto control = Compare(firstBaseline, sharperPath);
  EXPECT_FALSE(control->IsEqual()) << "exponent 1.2 passed as exponent 1.0";
  EXPECT_GT(control->GetNumberOfFailingPixels(), 100u);

  auto perturbed = ColorVolumeTest::ReadImage<RenderImage>(firstActual);
  auto pixel = perturbed->GetPixel({ { 128, 128 } });
  pixel[2] = static_cast<unsigned char>(pixel[2] > 127 ? pixel[2] - 3 : pixel[2] + 3);
  perturbed->SetPixel({ { 128, 128 } }, pixel);
  const std::string perturbedPath = ColorVolumeTest::OutputDir() + "/head_control_onepixel.png";
  ColorVolumeTest::WriteImage(perturbed.GetPointer(), perturbedPath);
  const auto one = Compare(firstBaseline, perturbedPath);
  EXPECT_FALSE(one->IsEqual());
  EXPECT_EQ(one->GetNumberOfFailingPixels(), 1u);
}
