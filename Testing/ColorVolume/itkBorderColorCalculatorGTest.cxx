/*=========================================================================
 *
 *  Tests of BorderColorCalculator: the mean of every slice's in-plane border.
 *
 *=========================================================================*/
#include "itkBorderColorCalculator.h"
#include "itkRGBPixel.h"

#include "ColorVolumeTestHelpers.h"

TEST(BorderColorCalculator, MeanOfTheInPlaneBorders)
{
  // 6 x 5 x 2: border pixels (x or y at an end) are (10, 20, 30) in slice 0 and (30, 40, 50) in
  // slice 1; the interior is white and does not count. Mean (20, 30, 40).
  using Image = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  const auto image =
    ColorVolumeTest::MakeImage<itk::RGBPixel<unsigned char>, 3>({ { 6, 5, 2 } }, [](const itk::Index<3> & i) {
      const bool border = i[0] == 0 || i[0] == 5 || i[1] == 0 || i[1] == 4;
      const unsigned char base = i[2] == 0 ? 10 : 30;
      const unsigned char c[3] = { static_cast<unsigned char>(border ? base : 255),
                                   static_cast<unsigned char>(border ? base + 10 : 255),
                                   static_cast<unsigned char>(border ? base + 20 : 255) };
      return itk::RGBPixel<unsigned char>(c);
    });
  auto calculator = itk::BorderColorCalculator<Image>::New();
  EXPECT_STREQ(calculator->GetNameOfClass(), "BorderColorCalculator");
  calculator->SetImage(image);
  calculator->Compute();
  EXPECT_EQ(int(calculator->GetBorderColor()[0]), 20);
  EXPECT_EQ(int(calculator->GetBorderColor()[1]), 30);
  EXPECT_EQ(int(calculator->GetBorderColor()[2]), 40);
  calculator->SetImage(Image::New());
  COLORVOL_EXPECT_ITK_EXCEPTION(calculator->Compute(), "BorderColorCalculator", "the image is missing or empty");
}
