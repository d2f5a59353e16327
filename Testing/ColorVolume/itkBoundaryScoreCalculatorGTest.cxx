/*=========================================================================
 *
 *  Tests of BoundaryScoreCalculator: precision, recall and F1 of a thresholded opacity against
 *  the boundary voxels, at the best of 100 thresholds, and the contrast.
 *
 *=========================================================================*/
#include "itkBoundaryScoreCalculator.h"

#include "ColorVolumeTestHelpers.h"

namespace
{
using FloatImage = itk::Image<float, 2>;
using MaskImage = itk::Image<unsigned char, 2>;
using Calculator = itk::BoundaryScoreCalculator<FloatImage, MaskImage>;
const itk::Size<2> Size = { { 10, 10 } };

MaskImage::Pointer
Boundary() // the first two rows, 20 of 100 voxels
{
  return ColorVolumeTest::MakeImage<unsigned char, 2>(
    Size, [](const itk::Index<2> & i) { return static_cast<unsigned char>(i[1] < 2 ? 1 : 0); });
}
} // namespace

TEST(BoundaryScoreCalculator, APerfectOpacityAndAHalfWrongOne)
{
  auto calculator = Calculator::New();
  EXPECT_STREQ(calculator->GetNameOfClass(), "BoundaryScoreCalculator");
  calculator->SetBoundaryImage(Boundary());
  // 0.8 on the boundary, 0.1 elsewhere: every threshold in (0.1, 0.8] is perfect; the first
  // one found (0.11) is kept. Contrast 0.7.
  calculator->SetOpacityImage(
    ColorVolumeTest::MakeImage<float, 2>(Size, [](const itk::Index<2> & i) { return i[1] < 2 ? 0.8f : 0.1f; }));
  calculator->Compute();
  EXPECT_DOUBLE_EQ(calculator->GetF1(), 1.0);
  EXPECT_DOUBLE_EQ(calculator->GetPrecision(), 1.0);
  EXPECT_DOUBLE_EQ(calculator->GetRecall(), 1.0);
  EXPECT_DOUBLE_EQ(calculator->GetThreshold(), 0.11);
  EXPECT_NEAR(calculator->GetContrast(), 0.7, 1e-7);
  // 0.9 on rows 0 and 2, 0 elsewhere: at any threshold, 10 of the 20 marked voxels are boundary
  // and 10 of the 20 boundary voxels are marked: precision = recall = F1 = 0.5.
  calculator->SetOpacityImage(ColorVolumeTest::MakeImage<float, 2>(
    Size, [](const itk::Index<2> & i) { return (i[1] == 0 || i[1] == 2) ? 0.9f : 0.0f; }));
  calculator->Compute();
  EXPECT_DOUBLE_EQ(calculator->GetF1(), 0.5);
  EXPECT_DOUBLE_EQ(calculator->GetPrecision(), 0.5);
  EXPECT_DOUBLE_EQ(calculator->GetRecall(), 0.5);
  EXPECT_NEAR(calculator->GetContrast(), 0.45 - 0.9 * 10.0 / 80.0, 1e-7);
}

TEST(BoundaryScoreCalculator, NothingToScoreAgainst)
{
  auto calculator = Calculator::New();
  calculator->SetOpacityImage(ColorVolumeTest::MakeImage<float, 2>(Size, [](const itk::Index<2> &) { return 0.5f; }));
  calculator->SetBoundaryImage(ColorVolumeTest::MakeImage<unsigned char, 2>(
    Size, [](const itk::Index<2> &) { return static_cast<unsigned char>(0); }));
  COLORVOL_EXPECT_ITK_EXCEPTION(
    calculator->Compute(), "BoundaryScoreCalculator", "the labels have no boundary to score against");
  calculator->SetBoundaryImage(ColorVolumeTest::MakeImage<unsigned char, 2>(
    { { 3, 3 } }, [](const itk::Index<2> &) { return static_cast<unsigned char>(1); }));
  COLORVOL_EXPECT_ITK_EXCEPTION(calculator->Compute(), "differs from BoundaryImage size");
}
