/*=========================================================================
 *
 *  Tests of ForegroundRegionCalculator: the box of what is not background, with its margin.
 *
 *=========================================================================*/
#include "itkForegroundRegionCalculator.h"
#include "itkRGBPixel.h"

#include "ColorVolumeTestHelpers.h"

namespace
{
using Image = itk::Image<itk::RGBPixel<unsigned char>, 3>;
} // namespace

TEST(ForegroundRegionCalculator, TheBoxOfTheSpecimenWithItsMargin)
{
  // White background, a red block over x 10..14, y 5..7, z 2..3, and one voxel only 20 codes off
  // white (within the tolerance, not foreground).
  const auto image =
    ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 3>({ { 30, 20, 8 } }, [](const itk::Index<3> & i) {
      const bool block = i[0] >= 10 && i[0] <= 14 && i[1] >= 5 && i[1] <= 7 && i[2] >= 2 && i[2] <= 3;
      const unsigned char faint = (i[0] == 25 && i[1] == 15 && i[2] == 6) ? 235 : 255;
      const unsigned char c[3] = { 255,
                                   block ? static_cast<unsigned char>(0) : faint,
                                   block ? static_cast<unsigned char>(0) : faint };
      return itk::RGBPixel<unsigned char>(c);
    });
  auto calculator = itk::ForegroundRegionCalculator<Image>::New();
  EXPECT_STREQ(calculator->GetNameOfClass(), "ForegroundRegionCalculator");
  calculator->SetImage(image);
  calculator->Compute();
  EXPECT_TRUE(calculator->GetForegroundFound());
  // Margin 3, cropped to the image in z (2 - 3 < 0).
  EXPECT_EQ(calculator->GetRegion().GetIndex(), (itk::Index<3>{ { 7, 2, 0 } }));
  EXPECT_EQ(calculator->GetRegion().GetSize(), (itk::Size<3>{ { 11, 9, 7 } }));
  calculator->SetMargin(0);
  calculator->SetTolerance(19.0); // now the faint voxel counts
  calculator->Compute();
  EXPECT_EQ(calculator->GetRegion().GetIndex(), (itk::Index<3>{ { 10, 5, 2 } }));
  EXPECT_EQ(calculator->GetRegion().GetSize(), (itk::Size<3>{ { 16, 11, 5 } }));
}

TEST(ForegroundRegionCalculator, AllBackgroundKeepsTheWholeImage)
{
  const auto image =
    ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 3>({ { 9, 7, 3 } }, [](const itk::Index<3> &) {
      return itk::RGBPixel<unsigned char>(static_cast<unsigned char>(250));
    });
  auto calculator = itk::ForegroundRegionCalculator<Image>::New();
  calculator->SetImage(image);
  calculator->Compute();
  EXPECT_FALSE(calculator->GetForegroundFound());
  EXPECT_EQ(calculator->GetRegion(), image->GetLargestPossibleRegion());
}
