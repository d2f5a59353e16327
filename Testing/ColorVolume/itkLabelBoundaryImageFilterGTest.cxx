/*=========================================================================
 *
 *  Tests of LabelBoundaryImageFilter: both sides of every label boundary, face neighbours only.
 *
 *=========================================================================*/
#include "itkLabelBoundaryImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"

#include "ColorVolumeTestHelpers.h"

namespace
{
using LabelImage = itk::Image<unsigned char, 3>;
using BoundaryImage = itk::Image<unsigned char, 3>;
using BoundaryFilter = itk::LabelBoundaryImageFilter<LabelImage, BoundaryImage>;
} // namespace

TEST(LabelBoundaryImageFilter, BothSidesOfAPlaneAndNoDiagonals)
{
  // Label 1 for x < 4, 2 elsewhere, and a single voxel of label 3 at (6, 6, 2): the planes x = 3
  // and x = 4 are boundary, so are the voxel and its 6 face neighbours, not its diagonal ones.
  const auto labels = ColorVolumeTest::MakeImage<unsigned char, 3>({ { 10, 10, 5 } }, [](const itk::Index<3> & i) {
    return static_cast<unsigned char>(i[0] == 6 && i[1] == 6 && i[2] == 2 ? 3 : (i[0] < 4 ? 1 : 2));
  });
  auto filter = BoundaryFilter::New();
  EXPECT_STREQ(filter->GetNameOfClass(), "LabelBoundaryImageFilter");
  filter->SetInput(labels);
  const auto out = ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer(), 4);
  size_t marked = 0;
  for (int z = 0; z < 5; ++z)
  {
    for (int y = 0; y < 10; ++y)
    {
      for (int x = 0; x < 10; ++x)
      {
        const int d = std::abs(x - 6) + std::abs(y - 6) + std::abs(z - 2);
        const bool expected = x == 3 || x == 4 || d <= 1;
        EXPECT_EQ(out->GetPixel({ { x, y, z } }), expected ? 1 : 0) << x << " " << y << " " << z;
        marked += out->GetPixel({ { x, y, z } });
      }
    }
  }
  EXPECT_EQ(marked, 2u * 10 * 5 + 7);
}

TEST(LabelBoundaryImageFilter, ThePhantomsLabelsAgainstTheDefinition)
{
  auto source = itk::PhotographicPhantomImageSource<itk::Image<itk::RGBPixel<unsigned char>, 3>>::New();
  source->SetSize({ { 48, 40, 10 } });
  source->Update();
  const LabelImage * labels = source->GetLabelOutput();
  auto filter = BoundaryFilter::New();
  filter->SetInput(labels);
  filter->Update();
  const auto size = labels->GetLargestPossibleRegion().GetSize();
  size_t boundary = 0;
  for (itk::IndexValueType z = 0; z < itk::IndexValueType(size[2]); ++z)
  {
    for (itk::IndexValueType y = 0; y < itk::IndexValueType(size[1]); ++y)
    {
      for (itk::IndexValueType x = 0; x < itk::IndexValueType(size[0]); ++x)
      {
        const itk::Index<3> i = { { x, y, z } };
        bool expected = false;
        for (unsigned int k = 0; k < 3; ++k)
        {
          for (const int step : { -1, 1 })
          {
            itk::Index<3> n = i;
            n[k] += step;
            expected = expected ||
                       (labels->GetLargestPossibleRegion().IsInside(n) && labels->GetPixel(n) != labels->GetPixel(i));
          }
        }
        EXPECT_EQ(filter->GetOutput()->GetPixel(i), expected ? 1 : 0);
        boundary += expected;
      }
    }
  }
  EXPECT_GT(boundary, 500u); // the phantom has tissues
}
