/*=========================================================================
 *
 *  Tests of PhotographicOpacityImageFilter: the feature, eq. 13 and the background suppression
 *  in one filter, the same bits as the separate filters, for every transfer function.
 *
 *=========================================================================*/
#include "itkBackgroundSuppressionImageFilter.h"
#include "itkPhotographicOpacityImageFilter.h"

#include "PhotographicTestPipeline.h"

namespace
{
using namespace PhotographicTest;
using Opacity = itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>;

/** The separate filters: feature, eq. 13, and (when \a suppress) background suppression. */
FloatImage::Pointer
SeparateOpacity(const RGBImage * rgb,
                TF tf,
                double scale,
                double exponent,
                bool suppress,
                const itk::RGBPixel<unsigned char> & background,
                double tolerance)
{
  auto transfer = itk::OpacityTransferImageFilter<FloatImage>::New();
  transfer->SetInput(SeparateFeature(rgb, tf));
  transfer->SetScale(scale);
  transfer->SetExponent(exponent);
  transfer->Update();
  if (!suppress)
  {
    return transfer->GetOutput();
  }
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(rgb);
  auto suppression = itk::BackgroundSuppressionImageFilter<LuvImage, FloatImage>::New();
  suppression->SetLuvImage(luv->GetOutput());
  suppression->SetOpacityImage(transfer->GetOutput());
  suppression->SetBackgroundRGB(background);
  suppression->SetTolerance(tolerance);
  suppression->Update();
  return suppression->GetOutput();
}
} // namespace

TEST(PhotographicOpacityImageFilter, EveryTransferFunctionIsTheSeparateFiltersBitForBit)
{
  const auto phantom = Phantom();
  const unsigned char blue[3] = { 40, 80, 185 };
  const itk::RGBPixel<unsigned char> medium(blue);
  auto filter = Opacity::New();
  EXPECT_STREQ(filter->GetNameOfClass(), "PhotographicOpacityImageFilter");
  filter->SetInput(phantom);
  for (const TF tf : itk::PhotographicTransferFunction::All())
  {
    for (const bool suppress : { false, true })
    {
      filter->SetTransferFunction(tf);
      filter->SetScaleToDefault();
      filter->SetExponent(tf == TF::LuvGradient ? 1.2 : 1.0);
      filter->SetSuppressBackground(suppress);
      filter->SetBackgroundRGB(medium);
      filter->SetBackgroundTolerance(15.0);
      const auto ours = ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer(), 4);
      const auto separate = SeparateOpacity(phantom,
                                            tf,
                                            itk::PhotographicTransferFunction::DefaultScale(tf),
                                            tf == TF::LuvGradient ? 1.2 : 1.0,
                                            suppress,
                                            medium,
                                            15.0);
      EXPECT_TRUE(ColorVolumeTest::BitIdentical(ours.GetPointer(), separate.GetPointer()))
        << tf << " suppress " << suppress;
    }
  }
  // Much of the medium is transparent with suppression, nothing without (negative control).
  const auto zeros = [&filter](bool suppress) {
    filter->SetTransferFunction(TF::L);
    filter->SetSuppressBackground(suppress);
    filter->Update();
    const FloatImage * out = filter->GetOutput();
    size_t n = 0;
    for (size_t i = 0; i < out->GetBufferedRegion().GetNumberOfPixels(); ++i)
    {
      n += out->GetBufferPointer()[i] == 0.0f ? 1 : 0;
    }
    return n;
  };
  EXPECT_GT(zeros(true), 40u * 36 * 12 / 10);
  EXPECT_EQ(zeros(false), 0u);
}

TEST(PhotographicOpacityImageFilter, ScaleDefaultsToTheTransferFunctions)
{
  auto filter = Opacity::New();
  EXPECT_DOUBLE_EQ(filter->GetScale(), 1.0 / 40.0); // luv-grad
  filter->SetTransferFunction(TF::RGBDot18);
  EXPECT_DOUBLE_EQ(filter->GetScale(), 1.0 / 120.0);
  filter->SetTransferFunction(TF::LuvDot16);
  EXPECT_DOUBLE_EQ(filter->GetScale(), 1.0);
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetScale(0.5));
  filter->SetTransferFunction(TF::U);
  EXPECT_DOUBLE_EQ(filter->GetScale(), 0.5); // a set scale stays
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetScaleToDefault());
  EXPECT_DOUBLE_EQ(filter->GetScale(), 1.0);
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetExponent(2.0));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetBackgroundTolerance(3.0));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SuppressBackgroundOn());
  filter->SetTransferFunctionByName("rgb-dot17");
  EXPECT_EQ(filter->GetTransferFunction(), TF::RGBDot17);
  COLORVOL_EXPECT_ITK_EXCEPTION(
    filter->SetTransferFunctionByName("bogus"), "TransferFunction must be one of L, u, v, rgb-grad", "got 'bogus'");
}

TEST(PhotographicOpacityImageFilter, BadParametersThrowAtUpdate)
{
  auto filter = Opacity::New();
  filter->SetInput(Phantom());
  filter->SetScale(-1.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "Scale must be finite and >= 0, got -1");
  filter->SetScaleToDefault();
  filter->SetExponent(0.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "Exponent must be finite and > 0, got 0");
  filter->SetExponent(1.0);
  filter->SuppressBackgroundOn();
  filter->SetBackgroundTolerance(std::nan(""));
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "BackgroundTolerance (dE*uv) must be finite and >= 0");
  filter->SetBackgroundTolerance(12.0);
  filter->Update();
  EXPECT_EQ(filter->GetOutput()->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 40, 36, 12 } }));
}
