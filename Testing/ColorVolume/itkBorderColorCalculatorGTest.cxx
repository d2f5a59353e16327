/*=========================================================================
 *
 *  Tests of BorderColorCalculator: the mean of every slice's in-plane border.
 *
 *=========================================================================*/
#include "itkBorderColorCalculator.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkRGBPixel.h"

#include <cmath>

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

TEST(BorderColorCalculator, FromAPipelineOnlyTheBorderIsGenerated)
{
  // The phantom from its source: the same color as from the whole volume in memory, with only
  // thin border strips generated; one-pixel-wide and one-row images count each pixel once.
  using Image = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  using Source = itk::PhotographicPhantomImageSource<Image>;
  for (const itk::Size<3> size : { itk::Size<3>{ { 40, 33, 6 } },
                                   itk::Size<3>{ { 1, 9, 3 } },
                                   itk::Size<3>{ { 7, 1, 2 } },
                                   itk::Size<3>{ { 2, 2, 1 } } })
  {
    auto whole = Source::New();
    whole->SetSize(size);
    whole->Update();
    auto reference = itk::BorderColorCalculator<Image>::New();
    reference->SetImage(whole->GetOutput());
    // The definition, pixel by pixel: the mean of every pixel with x or y at an end.
    double sum[3] = { 0, 0, 0 }, n = 0;
    itk::ImageRegionConstIteratorWithIndex<Image> it(whole->GetOutput(), whole->GetOutput()->GetBufferedRegion());
    for (; !it.IsAtEnd(); ++it)
    {
      const auto & i = it.GetIndex();
      if (i[0] == 0 || i[0] == itk::IndexValueType(size[0]) - 1 || i[1] == 0 ||
          i[1] == itk::IndexValueType(size[1]) - 1)
      {
        for (int c = 0; c < 3; ++c)
        {
          sum[c] += it.Get()[c];
        }
        n += 1;
      }
    }
    auto streamed = Source::New();
    streamed->SetSize(size);
    auto calculator = itk::BorderColorCalculator<Image>::New();
    calculator->SetImage(streamed->GetOutput());
    calculator->Compute();
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_EQ(int(calculator->GetBorderColor()[c]), int(std::lround(sum[c] / n))) << size;
    }
    const auto buffered = streamed->GetOutput()->GetBufferedRegion();
    EXPECT_TRUE(buffered.GetSize(0) == 1 || buffered.GetSize(1) == 1) << buffered;
  }
}
