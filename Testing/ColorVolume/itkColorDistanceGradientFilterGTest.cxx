/*=========================================================================
 *
 *  Tests of ColorDistanceGradientFilter (eq. 10-12) and its magnitude (eq. 14/15).
 *
 *=========================================================================*/
#include "itkColorDistanceGradientFilter.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkVectorMagnitudeImageFilter.h"
#include "itkRGBPixel.h"
#include "itkImageRegionIteratorWithIndex.h"

#include "ColorVolumeTestHelpers.h"

#include <cmath>
#include <cstring>
#include <functional>
#include <iostream>
#include <limits>

namespace
{
using LuvF = itk::Vector<float, 3>;
using RGB8 = itk::RGBPixel<unsigned char>;

using ColorVolumeTest::MakeImage;

double
LuvDistance(const LuvF & a, const LuvF & b)
{
  double s = 0;
  for (int c = 0; c < 3; ++c)
  {
    s += (double(a[c]) - double(b[c])) * (double(a[c]) - double(b[c]));
  }
  return std::sqrt(s);
}

const LuvF colorA = [] {
  LuvF v;
  v[0] = 52.5f;
  v[1] = 71.25f;
  v[2] = 20.0f;
  return v;
}();
const LuvF colorB = [] {
  LuvF v;
  v[0] = 83.0f;
  v[1] = 4.5f;
  v[2] = 38.75f;
  return v;
}();

/** A two-color step along \a axis at \a s: colorA below, colorB from s on. Checks every pixel of
 * the gradient: dE on that axis at s-1 and s, 0 everywhere else. */
template <unsigned int D>
void
CheckStep(const itk::Size<D> & size, unsigned int axis, itk::IndexValueType s)
{
  using ImageType = itk::Image<LuvF, D>;
  auto image = MakeImage<LuvF, D>(size, [&](const itk::Index<D> & i) { return i[axis] < s ? colorA : colorB; });
  auto filter = itk::ColorDistanceGradientFilter<ImageType>::New();
  filter->SetInput(image);
  filter->Update();
  const float dE = static_cast<float>(LuvDistance(colorA, colorB));
  using OutImage = typename itk::ColorDistanceGradientFilter<ImageType>::OutputImageType;
  itk::ImageRegionConstIteratorWithIndex<OutImage> it(filter->GetOutput(), filter->GetOutput()->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto i = it.GetIndex();
    for (unsigned int k = 0; k < D; ++k)
    {
      const bool beside = (k == axis) && (i[k] == s - 1 || i[k] == s);
      const float expected = beside ? dE : 0.0f;
      ASSERT_FLOAT_EQ(it.Get()[k], expected) << "axis " << axis << " pixel " << i << " component " << k;
    }
  }
}
} // namespace

TEST(ColorDistanceGradientFilter, StepAlongEachAxis3D)
{
  for (unsigned int axis = 0; axis < 3; ++axis)
  {
    CheckStep<3>(itk::Size<3>{ { 6, 7, 8 } }, axis, 3);
    CheckStep<3>(itk::Size<3>{ { 6, 7, 8 } }, axis, 1); // step next to the boundary
  }
}

TEST(ColorDistanceGradientFilter, StepAlongEachAxis2D)
{
  for (unsigned int axis = 0; axis < 2; ++axis)
  {
    CheckStep<2>(itk::Size<2>{ { 9, 5 } }, axis, 2);
  }
}

TEST(ColorDistanceGradientFilter, RGBVariantIsEuclideanRGBDistance)
{
  // eq. 12 on the raw 8-bit values: red | blue step gives 255 sqrt(2).
  using ImageType = itk::Image<RGB8, 2>;
  const unsigned char red[3] = { 255, 0, 0 }, blue[3] = { 0, 0, 255 };
  auto image =
    MakeImage<RGB8, 2>(itk::Size<2>{ { 6, 4 } }, [&](const itk::Index<2> & i) { return RGB8(i[0] < 3 ? red : blue); });
  auto filter = itk::ColorDistanceGradientFilter<ImageType>::New();
  filter->SetInput(image);
  filter->Update();
  EXPECT_FLOAT_EQ(filter->GetOutput()->GetPixel({ { 2, 1 } })[0], static_cast<float>(255.0 * std::sqrt(2.0)));
  EXPECT_FLOAT_EQ(filter->GetOutput()->GetPixel({ { 3, 1 } })[0], static_cast<float>(255.0 * std::sqrt(2.0)));
  EXPECT_EQ(filter->GetOutput()->GetPixel({ { 1, 1 } })[0], 0.0f);
  EXPECT_EQ(filter->GetOutput()->GetPixel({ { 2, 1 } })[1], 0.0f);
}

TEST(ColorDistanceGradientFilter, ImageSpacing)
{
  // With UseImageSpacing and Visible Human spacing (0.33, 0.33, 1.0): dE / (2 spacing).
  using ImageType = itk::Image<LuvF, 3>;
  const double dE = LuvDistance(colorA, colorB);
  for (unsigned int axis = 0; axis < 3; ++axis)
  {
    auto image = MakeImage<LuvF, 3>(itk::Size<3>{ { 5, 5, 5 } },
                                    [&](const itk::Index<3> & i) { return i[axis] < 2 ? colorA : colorB; });
    const double spacing[3] = { 0.33, 0.33, 1.0 };
    image->SetSpacing(spacing);
    auto filter = itk::ColorDistanceGradientFilter<ImageType>::New();
    filter->SetInput(image);
    filter->UseImageSpacingOn();
    filter->Update();
    itk::Index<3> at{ { 2, 2, 2 } };
    EXPECT_FLOAT_EQ(filter->GetOutput()->GetPixel(at)[axis], static_cast<float>(dE / (2.0 * spacing[axis])));
    filter->UseImageSpacingOff();
    filter->Update();
    EXPECT_FLOAT_EQ(filter->GetOutput()->GetPixel(at)[axis], static_cast<float>(dE));
  }
}

TEST(ColorDistanceGradientFilter, ChannelWeights)
{
  // The documented weighting: sqrt(sum_c (w_c dC_c)^2).
  using ImageType = itk::Image<LuvF, 2>;
  auto image =
    MakeImage<LuvF, 2>(itk::Size<2>{ { 4, 3 } }, [&](const itk::Index<2> & i) { return i[0] < 2 ? colorA : colorB; });
  auto filter = itk::ColorDistanceGradientFilter<ImageType>::New();
  filter->SetInput(image);
  const double dL = colorB[0] - colorA[0], du = colorB[1] - colorA[1], dv = colorB[2] - colorA[2];
  struct Case
  {
    double w[3];
    double expected;
  };
  const Case cases[] = {
    { { 1, 0, 0 }, std::abs(dL) },                              // achromatic
    { { 0, 1, 1 }, std::sqrt(du * du + dv * dv) },              // chromatic
    { { 2, 0, 1 }, std::sqrt(4 * dL * dL + dv * dv) },          // weighted
    { { 0.5, 3, 0 }, std::sqrt(0.25 * dL * dL + 9 * du * du) }, // weighted
    { { 1, 1, 1 }, std::sqrt(dL * dL + du * du + dv * dv) },    // plain eq. 11
  };
  for (const auto & c : cases)
  {
    filter->SetChannelWeights(itk::FixedArray<double, 3>(c.w));
    filter->Update();
    EXPECT_FLOAT_EQ(filter->GetOutput()->GetPixel({ { 1, 1 } })[0], static_cast<float>(c.expected))
      << c.w[0] << " " << c.w[1] << " " << c.w[2];
  }
}

TEST(ColorDistanceGradientFilter, NeumannBoundaryOnARamp)
{
  // A linear L* ramp of slope 3 along x: central distance 6 inside, 3 at the two ends (the
  // neighbour beyond the image is the pixel itself).
  using ImageType = itk::Image<LuvF, 2>;
  auto image = MakeImage<LuvF, 2>(itk::Size<2>{ { 7, 3 } }, [](const itk::Index<2> & i) {
    LuvF v;
    v[0] = 3.0f * i[0];
    v[1] = v[2] = 0.0f;
    return v;
  });
  auto filter = itk::ColorDistanceGradientFilter<ImageType>::New();
  filter->SetInput(image);
  filter->Update();
  for (itk::IndexValueType x = 0; x < 7; ++x)
  {
    for (itk::IndexValueType y = 0; y < 3; ++y)
    {
      const auto g = filter->GetOutput()->GetPixel({ { x, y } });
      EXPECT_EQ(g[0], (x == 0 || x == 6) ? 3.0f : 6.0f) << x;
      EXPECT_EQ(g[1], 0.0f);
    }
  }
}

TEST(ColorDistanceGradientFilter, OneVoxelThickImages)
{
  // A one-slice volume gives the 2-D result on x and y and 0 on z; a 1x1x1 volume gives 0.
  using Image3 = itk::Image<LuvF, 3>;
  using Image2 = itk::Image<LuvF, 2>;
  const auto color = [](itk::IndexValueType x, itk::IndexValueType y) {
    LuvF v;
    v[0] = float(10 * x + 3 * y * y);
    v[1] = float(x * y);
    v[2] = float(7 - x);
    return v;
  };
  auto vol =
    MakeImage<LuvF, 3>(itk::Size<3>{ { 5, 4, 1 } }, [&](const itk::Index<3> & i) { return color(i[0], i[1]); });
  auto img = MakeImage<LuvF, 2>(itk::Size<2>{ { 5, 4 } }, [&](const itk::Index<2> & i) { return color(i[0], i[1]); });
  auto f3 = itk::ColorDistanceGradientFilter<Image3>::New();
  f3->SetInput(vol);
  f3->Update();
  auto f2 = itk::ColorDistanceGradientFilter<Image2>::New();
  f2->SetInput(img);
  f2->Update();
  for (itk::IndexValueType x = 0; x < 5; ++x)
  {
    for (itk::IndexValueType y = 0; y < 4; ++y)
    {
      const auto a = f3->GetOutput()->GetPixel({ { x, y, 0 } });
      const auto b = f2->GetOutput()->GetPixel({ { x, y } });
      EXPECT_EQ(a[0], b[0]);
      EXPECT_EQ(a[1], b[1]);
      EXPECT_EQ(a[2], 0.0f);
    }
  }
  // A one-pixel-wide line along y, and a single voxel.
  auto line = MakeImage<LuvF, 3>(itk::Size<3>{ { 1, 6, 1 } }, [&](const itk::Index<3> & i) { return color(0, i[1]); });
  auto fl = itk::ColorDistanceGradientFilter<Image3>::New();
  fl->SetInput(line);
  fl->Update();
  EXPECT_EQ(fl->GetOutput()->GetPixel({ { 0, 2, 0 } })[0], 0.0f);
  EXPECT_FLOAT_EQ(fl->GetOutput()->GetPixel({ { 0, 2, 0 } })[1], float(LuvDistance(color(0, 3), color(0, 1))));
  auto single = MakeImage<LuvF, 3>(itk::Size<3>{ { 1, 1, 1 } }, [&](const itk::Index<3> &) { return colorA; });
  auto fs = itk::ColorDistanceGradientFilter<Image3>::New();
  fs->SetInput(single);
  fs->Update();
  for (unsigned int k = 0; k < 3; ++k)
  {
    EXPECT_EQ(fs->GetOutput()->GetPixel({ { 0, 0, 0 } })[k], 0.0f);
  }
}

TEST(ColorDistanceGradientFilter, MagnitudeIsITKVectorMagnitude)
{
  // eq. 14/15: the magnitude of the color distance gradient, with ITK's VectorMagnitudeImageFilter.
  using ImageType = itk::Image<LuvF, 3>;
  auto image = MakeImage<LuvF, 3>(itk::Size<3>{ { 6, 6, 6 } },
                                  [](const itk::Index<3> & i) { return (i[0] < 3 && i[1] < 3) ? colorA : colorB; });
  auto gradient = itk::ColorDistanceGradientFilter<ImageType>::New();
  gradient->SetInput(image);
  using GradientImage = itk::ColorDistanceGradientFilter<ImageType>::OutputImageType;
  auto magnitude = itk::VectorMagnitudeImageFilter<GradientImage, itk::Image<float, 3>>::New();
  magnitude->SetInput(gradient->GetOutput());
  magnitude->Update();
  const double dE = LuvDistance(colorA, colorB);
  // At the corner voxel (2, 2, z) both x and y see the step: |grad| = sqrt(2) dE.
  EXPECT_FLOAT_EQ(magnitude->GetOutput()->GetPixel({ { 2, 2, 4 } }), static_cast<float>(std::sqrt(2.0) * dE));
  EXPECT_FLOAT_EQ(magnitude->GetOutput()->GetPixel({ { 2, 0, 4 } }), static_cast<float>(dE));
  EXPECT_EQ(magnitude->GetOutput()->GetPixel({ { 0, 0, 0 } }), 0.0f);
  EXPECT_EQ(magnitude->GetOutput()->GetPixel({ { 5, 5, 5 } }), 0.0f);
}

TEST(ColorDistanceGradientFilter, RequestsOnlyThePaddedRegion)
{
  using ImageType = itk::Image<LuvF, 3>;
  auto image = MakeImage<LuvF, 3>(itk::Size<3>{ { 20, 10, 8 } }, [](const itk::Index<3> &) { return colorA; });
  auto source = ColorVolumeTest::MakeStreamingSource(image.GetPointer());
  auto filter = itk::ColorDistanceGradientFilter<ImageType>::New();
  filter->SetInput(source->GetOutput());
  filter->UpdateOutputInformation();
  itk::ImageRegion<3> request({ { 5, 0, 3 } }, { { 4, 10, 2 } });
  filter->GetOutput()->SetRequestedRegion(request);
  filter->Update();
  // Padded by one and cropped to the image: x 4..9, y 0..9, z 2..5.
  const itk::ImageRegion<3> expected({ { 4, 0, 2 } }, { { 6, 10, 4 } });
  EXPECT_EQ(source->GetOutput()->GetRequestedRegion(), expected);
  EXPECT_EQ(source->GetOutput()->GetBufferedRegion(), expected);
  ColorVolumeTest::ExpectProgressReported(filter.GetPointer());
}

TEST(ColorDistanceGradientFilter, ObjectBasicsAndBadParameters)
{
  using ImageType = itk::Image<LuvF, 3>;
  auto filter = itk::ColorDistanceGradientFilter<ImageType>::New();
  EXPECT_STREQ(filter->GetNameOfClass(), "ColorDistanceGradientFilter");
  EXPECT_FALSE(filter->GetUseImageSpacing());
  EXPECT_EQ(filter->GetChannelWeights(), (itk::FixedArray<double, 3>::Filled(1.0)));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetUseImageSpacing(true));
  COLORVOL_EXPECT_MTIME_BUMP(filter, UseImageSpacingOff());
  COLORVOL_EXPECT_MTIME_BUMP(filter, UseImageSpacingOn());
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetChannelWeights(itk::FixedArray<double, 3>::Filled(2.0)));
  std::ostringstream os;
  filter->Print(os);
  EXPECT_NE(os.str().find("ChannelWeights: [2, 2, 2]"), std::string::npos) << os.str();
  EXPECT_NE(os.str().find("UseImageSpacing: On"), std::string::npos);

  auto image = MakeImage<LuvF, 3>(itk::Size<3>{ { 3, 3, 3 } }, [](const itk::Index<3> &) { return colorA; });
  filter->SetInput(image);
  auto weights = itk::FixedArray<double, 3>::Filled(1.0);
  weights[1] = std::numeric_limits<double>::quiet_NaN();
  filter->SetChannelWeights(weights);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "ColorDistanceGradientFilter", "ChannelWeights[1]", "nan");
}

TEST(ColorDistanceGradientFilter, ThreadAndStreamInvariance2D)
{
  COLORVOL_REQUIRE_DATA(path, "visible-woman/VisibleWomanHeadSlice.png");
  using RGBImage = itk::Image<RGB8, 2>;
  using LuvImage = itk::Image<LuvF, 2>;
  auto image = ColorVolumeTest::ReadImage<RGBImage>(path);
  {
    auto source = ColorVolumeTest::MakeStreamingSource(image.GetPointer());
    auto filter = itk::ColorDistanceGradientFilter<RGBImage>::New();
    filter->SetInput(source->GetOutput());
    ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer());
  }
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(image);
  luv->Update();
  auto source = ColorVolumeTest::MakeStreamingSource(luv->GetOutput());
  auto filter = itk::ColorDistanceGradientFilter<LuvImage>::New();
  filter->SetInput(source->GetOutput());
  filter->UseImageSpacingOn();
  auto out = ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer(), 9);
  // Real anatomy has edges: a good share of the slice has a gradient above 1 dE.
  size_t edges = 0;
  const auto n = out->GetBufferedRegion().GetNumberOfPixels();
  for (size_t i = 0; i < n; ++i)
  {
    edges += out->GetBufferPointer()[i].GetNorm() > 1.0 ? 1 : 0;
  }
  EXPECT_GT(edges, n / 10);
}

TEST(ColorDistanceGradientFilter, ThreadAndStreamInvariance3D)
{
  COLORVOL_REQUIRE_DATA(path, "vhf-orbit/VHFColor.mhd");
  using RGBImage = itk::Image<RGB8, 3>;
  using LuvImage = itk::Image<LuvF, 3>;
  auto image = ColorVolumeTest::ReadImage<RGBImage>(path);
  {
    auto source = ColorVolumeTest::MakeStreamingSource(image.GetPointer());
    auto filter = itk::ColorDistanceGradientFilter<RGBImage, itk::Image<itk::Vector<double, 3>, 3>>::New();
    filter->SetInput(source->GetOutput());
    ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer());
  }
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(image);
  auto filter = itk::ColorDistanceGradientFilter<LuvImage>::New();
  filter->SetInput(luv->GetOutput()); // streams through the Luv filter too
  ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer(), 4);
}
