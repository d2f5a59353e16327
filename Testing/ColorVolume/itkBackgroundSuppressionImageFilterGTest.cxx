/*=========================================================================
 *
 *  Tests of BackgroundSuppressionImageFilter: opacity 0 exactly within the tolerance of the
 *  background color (dE*uv), unchanged elsewhere.
 *
 *=========================================================================*/
#include "itkBackgroundSuppressionImageFilter.h"

#include "ColorVolumeTestHelpers.h"

namespace
{
using LuvImage = itk::Image<itk::Vector<float, 3>, 2>;
using FloatImage = itk::Image<float, 2>;
using SuppressionFilter = itk::BackgroundSuppressionImageFilter<LuvImage, FloatImage>;
} // namespace

TEST(BackgroundSuppressionImageFilter, ZeroWithinTheToleranceOnly)
{
  // Colors at dE*uv 0 ... 19 from (50, 10, -20) along (3, 4, 0) / 5, opacity 0.5 + 0.01 x.
  const itk::Size<2> size = { { 20, 1 } };
  auto luv = ColorVolumeTest::MakeImage<itk::Vector<float, 3>, 2>(size, [](const itk::Index<2> & i) {
    itk::Vector<float, 3> c;
    c[0] = 50.0f + 0.6f * float(i[0]);
    c[1] = 10.0f + 0.8f * float(i[0]);
    c[2] = -20.0f;
    return c;
  });
  auto alpha =
    ColorVolumeTest::MakeImage<float, 2>(size, [](const itk::Index<2> & i) { return 0.5f + 0.01f * float(i[0]); });
  auto filter = SuppressionFilter::New();
  EXPECT_STREQ(filter->GetNameOfClass(), "BackgroundSuppressionImageFilter");
  filter->SetLuvImage(luv);
  filter->SetOpacityImage(alpha);
  SuppressionFilter::LuvType background;
  background[0] = 50.0;
  background[1] = 10.0;
  background[2] = -20.0;
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetBackgroundColor(background));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetTolerance(7.5));
  filter->Update();
  for (int x = 0; x < 20; ++x)
  {
    const float expected = double(x) < 7.5 - 1e-4 ? 0.0f : 0.5f + 0.01f * float(x);
    EXPECT_EQ(filter->GetOutput()->GetPixel({ { x, 0 } }), expected) << x;
  }
  ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer(), 3);
}

TEST(BackgroundSuppressionImageFilter, WhiteFromRGBAndBadParameters)
{
  auto filter = SuppressionFilter::New();
  filter->SetBackgroundRGB(itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255)));
  EXPECT_NEAR(filter->GetBackgroundColor()[0], 100.0, 1e-4);
  EXPECT_NEAR(filter->GetBackgroundColor()[1], 0.0, 1e-3);
  EXPECT_NEAR(filter->GetBackgroundColor()[2], 0.0, 1e-3);
  const itk::Size<2> size = { { 4, 4 } };
  filter->SetLuvImage(ColorVolumeTest::MakeImage<itk::Vector<float, 3>, 2>(
    size, [](const itk::Index<2> &) { return itk::Vector<float, 3>(50.0f); }));
  filter->SetOpacityImage(ColorVolumeTest::MakeImage<float, 2>(size, [](const itk::Index<2> &) { return 1.0f; }));
  filter->SetTolerance(-1.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(
    filter->Update(), "BackgroundSuppressionImageFilter", "Tolerance (dE*uv) must be finite and >= 0, got -1");
  filter->SetTolerance(0.0); // nothing is within 0 of the background: all kept
  filter->Update();
  EXPECT_EQ(filter->GetOutput()->GetPixel({ { 2, 2 } }), 1.0f);
}
