/*=========================================================================
 *
 *  Tests of PhotographicFeatureImageFilter: every transfer function's feature is the separate
 *  filters' bit for bit, streams and threads, and its gradient output is the gradient's.
 *
 *=========================================================================*/
#include "itkPhotographicFeatureImageFilter.h"

#include "PhotographicTestPipeline.h"

namespace
{
using namespace PhotographicTest;
using Feature = itk::PhotographicFeatureImageFilter<RGBImage, FloatImage>;
} // namespace

TEST(PhotographicFeatureImageFilter, EveryTransferFunctionIsTheSeparateFiltersBitForBit)
{
  const auto phantom = Phantom();
  auto filter = Feature::New();
  EXPECT_STREQ(filter->GetNameOfClass(), "PhotographicFeatureImageFilter");
  filter->SetInput(phantom);
  for (const TF tf : itk::PhotographicTransferFunction::All())
  {
    filter->SetTransferFunction(tf);
    const auto ours = ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer(), 5);
    const auto separate = SeparateFeature(phantom, tf);
    EXPECT_TRUE(ColorVolumeTest::BitIdentical(ours.GetPointer(), separate.GetPointer())) << tf;
  }
  // Back to a function after another: its feature again (the internal filters that did not change
  // still write this filter's output).
  filter->SetTransferFunction(TF::V); // the last component function of the loop
  filter->UpdateLargestPossibleRegion();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(filter->GetOutput(), SeparateFeature(phantom, TF::V).GetPointer()));
  filter->SetTransferFunction(TF::LuvDot18);
  filter->UpdateLargestPossibleRegion();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(filter->GetOutput(), SeparateFeature(phantom, TF::LuvDot18).GetPointer()));
  // Negative control: another function's feature differs.
  filter->SetTransferFunction(TF::LuvDot17);
  filter->UpdateLargestPossibleRegion();
  EXPECT_FALSE(ColorVolumeTest::BitIdentical(filter->GetOutput(), SeparateFeature(phantom, TF::LuvDot18).GetPointer()));
}

TEST(PhotographicFeatureImageFilter, RealDataAndItsGradientOutput)
{
  COLORVOL_REQUIRE_DATA(path, "vhf-orbit/VHFColor.mhd");
  const auto rgb = ColorVolumeTest::ReadImage<RGBImage>(path);
  auto filter = Feature::New();
  filter->SetInput(rgb);
  filter->SetTransferFunction(TF::RGBDot18);
  filter->ProduceGradientOn();
  filter->Update();
  GradientImage::Pointer gradient;
  const auto separate = SeparateFeature(rgb, TF::RGBDot18, &gradient);
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(filter->GetOutput(), separate.GetPointer()));
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(filter->GetGradientOutput(), gradient.GetPointer()));
  // The orbit's tissue has edges: the eq. 18 feature is not all zero.
  float largest = 0.0f;
  for (size_t i = 0; i < separate->GetBufferedRegion().GetNumberOfPixels(); ++i)
  {
    largest = std::max(largest, separate->GetBufferPointer()[i]);
  }
  EXPECT_GT(largest, 20.0f);
}

TEST(PhotographicFeatureImageFilter, ParametersAndBadInput)
{
  auto filter = Feature::New();
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetTransferFunction(TF::U));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetProfile(itk::ColorProfile::NTSC1953()));
  COLORVOL_EXPECT_MTIME_BUMP(filter, ProduceGradientOn());
  filter->SetInput(Phantom());
  COLORVOL_EXPECT_ITK_EXCEPTION(
    filter->Update(), "ProduceGradient needs a gradient transfer function", "TransferFunction::u");
  filter->ProduceGradientOff();
  filter->SetProfile(itk::ColorProfile::SRGB());
  filter->Update();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(filter->GetOutput(), SeparateFeature(Phantom(), TF::U).GetPointer()));
  auto empty = RGBImage::New();
  empty->SetRegions(RGBImage::SizeType{ { 0, 4, 4 } });
  empty->Allocate();
  filter->SetInput(empty);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "PhotographicFeatureImageFilter", "the input is empty");
}

TEST(PhotographicFeatureImageFilter, AComponentAgainAfterAGradientFunction)
{
  // The internal filters share this filter's output buffer: a component function run again after
  // another function must compute again, though its own filters did not change.
  const auto phantom = Phantom();
  auto filter = Feature::New();
  filter->SetInput(phantom);
  for (const TF tf : { TF::V, TF::LuvGradient, TF::V })
  {
    filter->SetTransferFunction(tf);
    filter->Update();
    EXPECT_TRUE(ColorVolumeTest::BitIdentical(filter->GetOutput(), SeparateFeature(phantom, tf).GetPointer())) << tf;
  }
}
