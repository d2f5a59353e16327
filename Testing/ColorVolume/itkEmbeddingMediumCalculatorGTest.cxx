/*=========================================================================
 *
 *  Tests of EmbeddingMediumCalculator and EmbeddingMediumModel: the medium of a real half-slice
 *  of the Visible Human Female (gel, frame, card), a synthetic medium with streaks and shadows, no
 *  medium in a crop inside tissue, an all-medium slice, a sample region.
 *
 *=========================================================================*/
#include "itkEmbeddingMediumCalculator.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageRegionIteratorWithIndex.h"

#include "ColorVolumeTestHelpers.h"
#include "EmbeddingMediumTestData.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace
{
using Slice = ColorVolumeTest::MediumSlice;
using ColorVolumeTest::SyntheticSection;
using Volume = itk::Image<itk::RGBPixel<unsigned char>, 3>;

/** The fraction of \a region's pixels (those \a counts, default all) that \a model calls medium. */
template <typename TImage, typename TCounts = bool (*)(const typename TImage::IndexType &)>
double
MediumFraction(
  const TImage * image,
  const itk::EmbeddingMediumModel & model,
  const typename TImage::RegionType & region,
  TCounts counts = [](const typename TImage::IndexType &) { return true; })
{
  itk::Functor::RGBToLuv<typename TImage::PixelType, itk::Vector<float, 3>> luv;
  size_t n = 0, in = 0;
  for (itk::ImageRegionConstIteratorWithIndex<TImage> it(image, region); !it.IsAtEnd(); ++it)
  {
    if (!counts(it.GetIndex()))
    {
      continue;
    }
    const auto p = it.Get();
    itk::Vector<float, 3> c;
    luv.Convert(&p, &c, 1);
    const double l[3] = { c[0], c[1], c[2] };
    ++n;
    in += model.Contains(l) ? 1 : 0;
  }
  return n ? double(in) / double(n) : -1.0;
}

Slice::RegionType
Box(long x, long y, unsigned long w, unsigned long h)
{
  Slice::RegionType r;
  r.SetIndex({ { x, y } });
  r.SetSize({ { w, h } });
  return r;
}

/** The fraction of the pixels of class \a cls that \a model calls medium. */
double
ClassFraction(const Slice * image,
              const itk::Image<unsigned char, 2> * classes,
              const itk::EmbeddingMediumModel & model,
              unsigned char cls)
{
  return MediumFraction(image, model, image->GetLargestPossibleRegion(), [&](const Slice::IndexType & index) {
    return classes->GetPixel(index) == cls;
  });
}
} // namespace

TEST(EmbeddingMediumCalculator, RealHalfSliceGelWithItsShadowNotTheTissue)
{
  // avf1432a_left.png: the thorax and arm in blue gel, a dark shadow in the gel, the black frame,
  // a gray card. Boxes picked by eye on the picture: bright gel with streaks, the shadow, and
  // three tissues (dark thoracic tissue, subcutaneous fat, arm muscle). The gel's L*u*v* was
  // measured independently (numpy, over the 100 x 100 box at (400, 700)): (33.5, -18.2, -30.8).
  COLORVOL_REQUIRE_DATA(path, "vhf-gel/avf1432a_left.png");
  const auto slice = ColorVolumeTest::ReadImage<Slice>(path);
  auto calculator = itk::EmbeddingMediumCalculator<Slice>::New();
  calculator->SetImage(slice);
  calculator->Compute();
  const itk::EmbeddingMediumModel & model = calculator->GetModel();
  ASSERT_TRUE(model.Found()) << calculator->GetFinding();
  EXPECT_NE(calculator->GetFinding().find("inside a dark frame"), std::string::npos) << calculator->GetFinding();
  const auto main = *std::max_element(
    model.clusters.begin(), model.clusters.end(), [](const auto & a, const auto & b) { return a.share < b.share; });
  const double gel[3] = { 33.5, -18.2, -30.8 };
  EXPECT_LT(std::sqrt(std::pow(main.mean[0] - gel[0], 2) + std::pow(main.mean[1] - gel[1], 2) +
                      std::pow(main.mean[2] - gel[2], 2)),
            6.0)
    << calculator->GetFinding();
  EXPECT_GE(MediumFraction(slice.GetPointer(), model, Box(300, 600, 200, 200)), 0.99);
  EXPECT_GE(MediumFraction(slice.GetPointer(), model, Box(400, 700, 100, 100)), 0.99);
  EXPECT_GE(MediumFraction(slice.GetPointer(), model, Box(510, 770, 80, 100)), 0.9);   // the shadow
  EXPECT_LE(MediumFraction(slice.GetPointer(), model, Box(760, 300, 140, 200)), 0.01); // dark tissue
  EXPECT_LE(MediumFraction(slice.GetPointer(), model, Box(600, 600, 60, 80)), 0.01);   // fat
  EXPECT_LE(MediumFraction(slice.GetPointer(), model, Box(360, 280, 120, 120)), 0.01); // arm
  // Negative control: the old default, the border's white-or-mean color, is not this medium.
  const double white[3] = { 100.0, 0.0, 0.0 };
  EXPECT_EQ(
    MediumFraction(slice.GetPointer(), itk::EmbeddingMediumModel::FromColor(white, 12.0), Box(400, 700, 100, 100)),
    0.0);

  // A sample region of bright gel gives a model of that gel.
  calculator->SetSampleRegion(Box(400, 700, 100, 100));
  calculator->Compute();
  ASSERT_TRUE(calculator->GetModel().Found());
  EXPECT_NE(calculator->GetFinding().find("sample region"), std::string::npos);
  EXPECT_GE(MediumFraction(slice.GetPointer(), calculator->GetModel(), Box(400, 700, 100, 100)), 0.98);
  EXPECT_LE(MediumFraction(slice.GetPointer(), calculator->GetModel(), Box(600, 600, 60, 80)), 0.01);
  calculator->SetSampleRegion(Box(1000, 700, 100, 100)); // beyond the slice's 1024 columns
  COLORVOL_EXPECT_ITK_EXCEPTION(calculator->Compute(), "SampleRegion", "not inside the slices");
}

TEST(EmbeddingMediumCalculator, SyntheticMediumWithStreaksShadowAndACard)
{
  for (const bool card : { false, true })
  {
    itk::Image<unsigned char, 2>::Pointer classes;
    const auto section = SyntheticSection(classes, card);
    auto calculator = itk::EmbeddingMediumCalculator<Slice>::New();
    calculator->SetImage(section);
    calculator->Compute();
    const auto & model = calculator->GetModel();
    ASSERT_TRUE(model.Found()) << calculator->GetFinding();
    EXPECT_NE(calculator->GetFinding().find("inside a dark frame"), std::string::npos);
    EXPECT_GE(ClassFraction(section, classes, model, 1), 0.99) << calculator->GetFinding();
    // The model's radius holds 99 % of the medium's own sampled pixels: about 1 % of the medium
    // stays by design, a little more in the tail of the lighter streaks.
    EXPECT_GE(ClassFraction(section, classes, model, 2), 0.97) << "streaks; " << calculator->GetFinding();
    EXPECT_GE(ClassFraction(section, classes, model, 3), 0.95) << "shadow; " << calculator->GetFinding();
    EXPECT_LE(ClassFraction(section, classes, model, 4), 0.01) << "specimen; " << calculator->GetFinding();
    if (card)
    {
      EXPECT_LE(ClassFraction(section, classes, model, 5), 0.01) << "card; " << calculator->GetFinding();
    }
  }
}

TEST(EmbeddingMediumCalculator, AStackIsEstimatedOnceFromItsSlicesAndTheSameEveryTime)
{
  // Six slices of the synthetic section: one model for the stack, the one slice's (the slices
  // are the same), and the same at every Compute.
  itk::Image<unsigned char, 2>::Pointer classes;
  const auto section = SyntheticSection(classes);
  auto stack = Volume::New();
  stack->SetRegions(itk::Size<3>{ { 240, 200, 6 } });
  stack->Allocate();
  for (itk::ImageRegionIteratorWithIndex<Volume> it(stack, stack->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    it.Set(section->GetPixel({ { it.GetIndex()[0], it.GetIndex()[1] } }));
  }
  auto one = itk::EmbeddingMediumCalculator<Slice>::New();
  one->SetImage(section);
  one->Compute();
  auto all = itk::EmbeddingMediumCalculator<Volume>::New();
  all->SetImage(stack);
  all->Compute();
  ASSERT_TRUE(all->GetModel().Found());
  ASSERT_EQ(all->GetModel().clusters.size(), one->GetModel().clusters.size());
  for (size_t k = 0; k < one->GetModel().clusters.size(); ++k)
  {
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_NEAR(all->GetModel().clusters[k].mean[a], one->GetModel().clusters[k].mean[a], 1e-6);
    }
  }
  EXPECT_NEAR(all->GetModel().radius, one->GetModel().radius, 1e-9);
  const std::string first = all->GetFinding();
  all->Compute();
  EXPECT_EQ(all->GetFinding(), first);
}

TEST(EmbeddingMediumCalculator, NoMediumInsideTissueAllMediumWhenThereIsNothingElse)
{
  // The real orbit crop (fat, muscle, the globe; no medium at its borders): nothing is medium.
  COLORVOL_REQUIRE_DATA(orbit, "vhf-orbit/VHFColor.mhd");
  auto crop = itk::EmbeddingMediumCalculator<Volume>::New();
  crop->SetImage(ColorVolumeTest::ReadImage<Volume>(orbit));
  crop->Compute();
  EXPECT_FALSE(crop->GetModel().Found());
  EXPECT_EQ(crop->GetFinding().rfind("no medium", 0), 0u) << crop->GetFinding();
  // Synthetic tissue everywhere: no medium either.
  itk::Image<unsigned char, 2>::Pointer classes;
  auto tissue = itk::EmbeddingMediumCalculator<Slice>::New();
  const auto noMedium = SyntheticSection(classes, false, false);
  tissue->SetImage(noMedium);
  tissue->Compute();
  EXPECT_FALSE(tissue->GetModel().Found()) << tissue->GetFinding();
  // An all-medium slice (the gel's blue and noise, no frame): all of it is medium.
  auto gel = Slice::New();
  gel->SetRegions(itk::Size<2>{ { 120, 90 } });
  gel->Allocate();
  uint32_t state = 7u;
  for (itk::ImageRegionIteratorWithIndex<Slice> it(gel, gel->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    state = state * 1664525u + 1013904223u;
    const int n = int((state >> 16) % 17u) - 8;
    const unsigned char rgb[3] = { static_cast<unsigned char>(40 + n),
                                   static_cast<unsigned char>(80 + n),
                                   static_cast<unsigned char>(185 + n) };
    it.Set(itk::RGBPixel<unsigned char>(rgb));
  }
  auto medium = itk::EmbeddingMediumCalculator<Slice>::New();
  medium->SetImage(gel);
  medium->Compute();
  ASSERT_TRUE(medium->GetModel().Found()) << medium->GetFinding();
  EXPECT_GE(MediumFraction(gel.GetPointer(), medium->GetModel(), gel->GetLargestPossibleRegion()), 0.99);
}

TEST(EmbeddingMediumCalculator, RealHeadSliceWhiteBackground)
{
  COLORVOL_REQUIRE_DATA(path, "vhp-head/1080.jpg");
  const auto slice = ColorVolumeTest::ReadImage<Slice>(path);
  auto calculator = itk::EmbeddingMediumCalculator<Slice>::New();
  calculator->SetImage(slice);
  calculator->Compute();
  ASSERT_TRUE(calculator->GetModel().Found()) << calculator->GetFinding();
  EXPECT_GT(calculator->GetModel().clusters[0].mean[0], 95.0) << calculator->GetFinding();
  EXPECT_GE(MediumFraction(slice.GetPointer(), calculator->GetModel(), Box(0, 0, 512, 10)), 0.99);
  // A uniform medium keeps the single color's tolerance: the 12 dE*uv sphere around its mean.
  const auto & white = calculator->GetModel();
  ASSERT_EQ(white.clusters.size(), 1u) << calculator->GetFinding();
  const auto & c = white.clusters[0].mean;
  const double in[3] = { c[0] - 11.5, c[1], c[2] }, out[3] = { c[0] - 12.5, c[1], c[2] };
  EXPECT_TRUE(white.Contains(in)) << calculator->GetFinding();
  EXPECT_FALSE(white.Contains(out)) << calculator->GetFinding();
}

TEST(EmbeddingMediumModel, FromColorIsTheToleranceSphere)
{
  const double luv[3] = { 50.0, 10.0, -20.0 };
  const auto model = itk::EmbeddingMediumModel::FromColor(luv, 12.0);
  ASSERT_TRUE(model.Found());
  const double inside[3] = { 50.0 + 11.9, 10.0, -20.0 }, outside[3] = { 50.0, 10.0 - 12.1, -20.0 };
  EXPECT_TRUE(model.Contains(inside));
  EXPECT_FALSE(model.Contains(outside));
  const double nan[3] = { std::nan(""), 0.0, 0.0 };
  EXPECT_FALSE(model.Contains(nan));
  EXPECT_FALSE(itk::EmbeddingMediumModel{}.Contains(luv)); // no medium: nothing is medium
}
