/*=========================================================================
 *
 *  Tests of PhotographicPhantomImageSource: tissues and colors, determinism, streaming,
 *  per-muscle fibre orientation, bad parameters.
 *
 *=========================================================================*/
#include "itkPhotographicPhantomImageSource.h"

#include "ColorVolumeTestHelpers.h"
#include "gtest/gtest-spi.h"

#include <array>
#include <cmath>

namespace
{
using Source = itk::PhotographicPhantomImageSource<>;
using ColorImage = Source::OutputImageType;
using LabelImage = Source::LabelImageType;

Source::Pointer
MakeSource(unsigned int x, unsigned int y, unsigned int z, double sx = 1.0, double sy = 1.0, double sz = 1.0)
{
  auto source = Source::New();
  source->SetSize({ { x, y, z } });
  Source::SpacingType spacing;
  spacing[0] = sx;
  spacing[1] = sy;
  spacing[2] = sz;
  source->SetSpacing(spacing);
  return source;
}
} // namespace

TEST(PhotographicPhantomImageSource, TissuesHaveTheirColors)
{
  auto source = MakeSource(160, 128, 8, 0.5, 0.5, 2.0);
  source->Update();
  const ColorImage * color = source->GetOutput();
  const LabelImage * labels = source->GetLabelOutput();
  std::array<size_t, Source::NumberOfLabels> count{};
  std::array<std::array<double, 3>, Source::NumberOfLabels> mean{};
  const size_t n = color->GetBufferedRegion().GetNumberOfPixels();
  for (size_t i = 0; i < n; ++i)
  {
    const unsigned int l = labels->GetBufferPointer()[i];
    ASSERT_LT(l, unsigned(Source::NumberOfLabels));
    ++count[l];
    for (int c = 0; c < 3; ++c)
    {
      mean[l][c] += color->GetBufferPointer()[i][c];
    }
  }
  for (unsigned int l = 0; l < Source::NumberOfLabels; ++l)
  {
    ASSERT_GT(count[l], 50u) << "label " << l << " missing";
    for (int c = 0; c < 3; ++c)
    {
      mean[l][c] /= double(count[l]);
    }
  }
  EXPECT_GT(mean[Source::Medium][2], mean[Source::Medium][0] + 100); // blue medium
  EXPECT_GT(mean[Source::Fat][0], 200);                              // pale yellow fat
  EXPECT_GT(mean[Source::Fat][1], 190);
  EXPECT_LT(mean[Source::Fat][2], 170);
  for (unsigned int m = Source::MuscleA; m <= Source::MuscleC; ++m)
  {
    EXPECT_GT(mean[m][0], 2.5 * mean[m][1]) << "muscle " << m << " is red";
  }
  EXPECT_GT(mean[Source::BoneCortex][2], 190); // off-white cortex
  EXPECT_LT(mean[Source::BoneMarrow][0] + mean[Source::BoneMarrow][1] + mean[Source::BoneMarrow][2],
            mean[Source::BoneCortex][0] + mean[Source::BoneCortex][1] + mean[Source::BoneCortex][2] - 200);
  EXPECT_LT(mean[Source::Organ][0], mean[Source::MuscleA][0]); // darker than muscle
  // The body is surrounded by medium: the corners are medium, the centre is not.
  EXPECT_EQ(labels->GetPixel({ { 0, 0, 0 } }), Source::Medium);
  EXPECT_NE(labels->GetPixel({ { 80, 64, 4 } }), Source::Medium);
}

TEST(PhotographicPhantomImageSource, SameParametersSameVoxels)
{
  auto a = MakeSource(40, 32, 6);
  auto b = MakeSource(40, 32, 6);
  a->Update();
  b->Update();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(a->GetOutput(), b->GetOutput()));
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(a->GetLabelOutput(), b->GetLabelOutput()));
  b->SetSeed(2);
  b->Update();
  EXPECT_FALSE(ColorVolumeTest::BitIdentical(a->GetOutput(), b->GetOutput())) << "the seed changes the noise";
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(a->GetLabelOutput(), b->GetLabelOutput())) << "not the anatomy";
}

TEST(PhotographicPhantomImageSource, StreamsAndGeneratesOnlyWhatIsAsked)
{
  auto source = MakeSource(48, 40, 12, 0.33, 0.33, 1.0);
  auto whole = ColorVolumeTest::ExpectThreadAndStreamInvariance(source.GetPointer(), 5);
  source->UpdateLargestPossibleRegion();
  auto wholeLabels = ColorVolumeTest::DeepCopy(source->GetLabelOutput());
  auto streamer = itk::StreamingImageFilter<LabelImage, LabelImage>::New();
  streamer->SetInput(source->GetLabelOutput());
  streamer->SetNumberOfStreamDivisions(6);
  source->Modified();
  streamer->Update();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(wholeLabels.GetPointer(), streamer->GetOutput()));

  // A sub-region alone: only it is generated, with the same voxels as in the whole volume.
  auto part = MakeSource(48, 40, 12, 0.33, 0.33, 1.0);
  const itk::ImageRegion<3> request({ { 10, 5, 7 } }, { { 9, 11, 3 } });
  part->UpdateOutputInformation();
  part->GetOutput()->SetRequestedRegion(request);
  part->Update();
  EXPECT_EQ(part->GetOutput()->GetBufferedRegion(), request);
  itk::ImageRegionConstIteratorWithIndex<ColorImage> it(part->GetOutput(), request);
  for (; !it.IsAtEnd(); ++it)
  {
    ASSERT_EQ(it.Get(), whole->GetPixel(it.GetIndex()));
  }
  ColorVolumeTest::ExpectProgressReported(source.GetPointer());
}

TEST(PhotographicPhantomImageSource, FibreDirectionDiffersPerMuscle)
{
  // The structure tensor of the red channel inside each muscle: its dominant gradient direction is
  // across the fibres, at 90, 150 and 210 (= 30) degrees for fibres at 0, 60 and 120 degrees.
  auto source = MakeSource(256, 208, 2, 0.5, 0.5, 1.0);
  source->SetNoiseAmplitude(0.0);
  source->Update();
  const ColorImage * color = source->GetOutput();
  const LabelImage * labels = source->GetLabelOutput();
  for (unsigned int m = 0; m < 3; ++m)
  {
    double sxx = 0, syy = 0, sxy = 0;
    for (itk::IndexValueType y = 1; y < 207; ++y)
    {
      for (itk::IndexValueType x = 1; x < 255; ++x)
      {
        bool inside = true;
        for (const auto & o : { itk::Index<3>{ { x, y, 0 } },
                                itk::Index<3>{ { x - 1, y, 0 } },
                                itk::Index<3>{ { x + 1, y, 0 } },
                                itk::Index<3>{ { x, y - 1, 0 } },
                                itk::Index<3>{ { x, y + 1, 0 } } })
        {
          inside = inside && labels->GetPixel(o) == Source::MuscleA + m;
        }
        if (!inside)
        {
          continue;
        }
        const double gx = double(color->GetPixel({ { x + 1, y, 0 } })[0]) - color->GetPixel({ { x - 1, y, 0 } })[0];
        const double gy = double(color->GetPixel({ { x, y + 1, 0 } })[0]) - color->GetPixel({ { x, y - 1, 0 } })[0];
        sxx += gx * gx;
        syy += gy * gy;
        sxy += gx * gy;
      }
    }
    const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy) * 180.0 / itk::Math::pi; // in (-90, 90]
    const double expected = std::fmod(60.0 * m + 90.0, 180.0);                         // 90, 150, 30
    double diff = std::fmod(std::abs(angle - expected), 180.0);
    diff = std::min(diff, 180.0 - diff);
    EXPECT_LT(diff, 10.0) << "muscle " << m << ": gradient at " << angle << " degrees";
  }
}

TEST(PhotographicPhantomImageSource, AnySizeAndBadParameters)
{
  auto tiny = MakeSource(3, 2, 1);
  EXPECT_NO_THROW(tiny->Update());
  auto source = MakeSource(8, 8, 2);
  EXPECT_STREQ(source->GetNameOfClass(), "PhotographicPhantomImageSource");
  COLORVOL_EXPECT_MTIME_BUMP(source, SetSeed(5));
  COLORVOL_EXPECT_MTIME_BUMP(source, SetNoiseAmplitude(1.0));
  COLORVOL_EXPECT_MTIME_BUMP(source, SetFibrePeriod(2.0));
  std::ostringstream os;
  source->Print(os);
  EXPECT_NE(os.str().find("Seed: 5"), std::string::npos);
  source->SetSize({ { 8, 0, 2 } });
  COLORVOL_EXPECT_ITK_EXCEPTION(source->Update(), "PhotographicPhantomImageSource", "Size", "[8, 0, 2]");
  source->SetSize({ { 8, 8, 2 } });
  Source::SpacingType bad;
  bad.Fill(1.0);
  bad[2] = -1.0;
  source->SetSpacing(bad);
  COLORVOL_EXPECT_ITK_EXCEPTION(source->Update(), "Spacing", "-1");
}

namespace
{
/** The voxels of \a source's buffered region that differ from VoxelAt, the voxel-by-voxel
 * definition. */
template <typename TSource>
size_t
CountVoxelsNotAsDefined(const TSource * source)
{
  size_t mismatches = 0;
  const auto * labels = source->GetLabelOutput();
  itk::ImageRegionConstIteratorWithIndex<typename TSource::OutputImageType> it(
    source->GetOutput(), source->GetOutput()->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    uint8_t label = 255;
    const auto expected = source->VoxelAt(it.GetIndex(), &label);
    if (!(it.Get() == expected) || labels->GetPixel(it.GetIndex()) != label)
    {
      if (++mismatches < 5)
      {
        ADD_FAILURE() << "voxel " << it.GetIndex() << ": " << it.Get() << " label "
                      << int(labels->GetPixel(it.GetIndex())) << ", defined " << expected << " label " << int(label);
      }
    }
  }
  return mismatches;
}

template <typename TSource>
void
ExpectEveryVoxelAsDefined(TSource * source, const itk::ImageRegion<3> & region)
{
  source->UpdateOutputInformation();
  source->GetOutput()->SetRequestedRegion(region);
  source->Update();
  ASSERT_EQ(source->GetOutput()->GetBufferedRegion(), region);
  EXPECT_EQ(CountVoxelsNotAsDefined(source), 0u);
}
} // namespace

// The source labels whole runs of a line at once, from where the line crosses the phantom's
// conics: every voxel must still be what the voxel-by-voxel definition gives, for any size,
// spacing, origin and region, 8-bit and float.
TEST(PhotographicPhantomImageSource, LineByLineEqualsTheVoxelDefinition)
{
  struct Case
  {
    std::array<unsigned int, 3> size;
    std::array<double, 3> spacing, origin;
    itk::ImageRegion<3> region;
  };
  const Case cases[] = {
    { { 256, 208, 6 }, { 0.5, 0.5, 2.0 }, { 0, 0, 0 }, itk::ImageRegion<3>({ { 0, 0, 0 } }, { { 256, 208, 6 } }) },
    { { 301, 187, 5 },
      { 0.33, 0.41, 1.0 },
      { -120.5, 37.25, 1e4 },
      itk::ImageRegion<3>({ { 0, 0, 0 } }, { { 301, 187, 5 } }) },
    { { 997, 613, 3 }, { 1.0, 1.0, 1.0 }, { 0, 0, 0 }, itk::ImageRegion<3>({ { 7, 0, 0 } }, { { 983, 613, 3 } }) },
    { { 512, 400, 4 },
      { 0.2, 0.2, 1.0 },
      { 1e6, -1e6, 0 },
      itk::ImageRegion<3>({ { 200, 100, 1 } }, { { 111, 250, 2 } }) },
  };
  for (const Case & c : cases)
  {
    auto source = MakeSource(c.size[0], c.size[1], c.size[2], c.spacing[0], c.spacing[1], c.spacing[2]);
    Source::PointType origin;
    for (unsigned int k = 0; k < 3; ++k)
    {
      origin[k] = c.origin[k];
    }
    source->SetOrigin(origin);
    ExpectEveryVoxelAsDefined(source.GetPointer(), c.region);
  }
  using FloatSource = itk::PhotographicPhantomImageSource<itk::Image<itk::RGBPixel<float>, 3>>;
  auto floatSource = FloatSource::New();
  floatSource->SetSize({ { 240, 200, 3 } });
  floatSource->SetFibrePeriod(3.5);
  floatSource->SetNoiseAmplitude(9.0);
  ExpectEveryVoxelAsDefined(floatSource.GetPointer(), itk::ImageRegion<3>({ { 0, 0, 0 } }, { { 240, 200, 3 } }));

  // Negative control: one changed voxel is found.
  auto control = MakeSource(64, 48, 2);
  control->Update();
  control->GetLabelOutput()->GetBufferPointer()[1000] ^= 1;
  EXPECT_NONFATAL_FAILURE(EXPECT_EQ(CountVoxelsNotAsDefined(control.GetPointer()), 1u), "voxel [40, 15, 0]");
}

// The noise divides a 32-bit hash by 2^32 - 1 with a product and an FMA correction: it must be the
// correctly rounded quotient (checked here on every 4099th value and the ends of the range).
TEST(PhotographicPhantomImageSource, NoiseQuotientIsTheDivision)
{
  size_t differ = 0, checked = 0;
  auto check = [&](uint64_t v) {
    const double x = double(v);
    differ += itk::PhantomDetail::UnitQuotient(x) != x / 4294967295.0;
    ++checked;
  };
  for (uint64_t v = 0; v <= 0xffffffffull; v += 4099)
  {
    check(v);
  }
  for (uint64_t v = 0; v < 100000; ++v)
  {
    check(v);
    check(0xffffffffull - v);
  }
  EXPECT_EQ(differ, 0u) << "of " << checked;
  // Negative control: the plain product with the reciprocal is not always the quotient.
  size_t productDiffers = 0;
  for (uint64_t v = 2097153; v < 2097153 + 100000; ++v)
  {
    productDiffers += double(v) * (1.0 / 4294967295.0) != double(v) / 4294967295.0;
  }
  EXPECT_GT(productDiffers, 0u);
}
