/*=========================================================================
 *
 *  Tests of SpecimenMaskImageFilter: the specimen inside the medium and not the frame, a card or
 *  a marker; a specimen the frame cuts; an all-medium slice; no medium; the phantom's body against
 *  its labels; the real half-slice against its reference mask; threads and streams.
 *
 *=========================================================================*/
#include "itkEmbeddingMediumCalculator.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkSpecimenMaskImageFilter.h"
#include "itkStreamingImageFilter.h"

#include "ColorVolumeTestHelpers.h"
#include "EmbeddingMediumTestData.h"

#include <memory>

namespace
{
using Slice = ColorVolumeTest::MediumSlice;
using Volume = itk::Image<itk::RGBPixel<unsigned char>, 3>;
using Mask2 = itk::Image<unsigned char, 2>;
using Mask3 = itk::Image<unsigned char, 3>;
using ColorVolumeTest::SyntheticSection;

template <typename TImage>
std::shared_ptr<const itk::EmbeddingMediumModel>
FindMedium(const TImage * image, std::string * finding = nullptr)
{
  auto calculator = itk::EmbeddingMediumCalculator<TImage>::New();
  calculator->SetImage(image);
  calculator->Compute();
  if (finding)
  {
    *finding = calculator->GetFinding();
  }
  return std::make_shared<const itk::EmbeddingMediumModel>(calculator->GetModel());
}

template <typename TImage, typename TMask = itk::Image<unsigned char, TImage::ImageDimension>>
typename TMask::Pointer
SpecimenMask(const TImage * image,
             std::shared_ptr<const itk::EmbeddingMediumModel> model,
             double minimumChroma = 8.0,
             double maximumHueDifference = 60.0)
{
  auto filter = itk::SpecimenMaskImageFilter<TImage, TMask>::New();
  filter->SetInput(image);
  filter->SetMediumModel(std::move(model));
  filter->SetMinimumChroma(minimumChroma);
  filter->SetMaximumHueDifference(maximumHueDifference);
  filter->Update();
  typename TMask::Pointer mask = filter->GetOutput();
  mask->DisconnectPipeline();
  return mask;
}

/** The share of the pixels where \a select holds that \a mask keeps. */
template <typename TMask, typename TSelect>
double
KeptShare(const TMask * mask, TSelect select)
{
  size_t n = 0, kept = 0;
  for (itk::ImageRegionConstIteratorWithIndex<TMask> it(mask, mask->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    if (select(it.GetIndex()))
    {
      ++n;
      kept += it.Get() != 0 ? 1 : 0;
    }
  }
  return n ? double(kept) / double(n) : -1.0;
}

double
ClassKept(const Mask2 * mask, const Mask2 * classes, unsigned char cls)
{
  return KeptShare(mask, [&](const Mask2::IndexType & i) { return classes->GetPixel(i) == cls; });
}
} // namespace

TEST(SpecimenMaskImageFilter, TheDiscInsideTheMediumNotTheFrameTheCardOrTheGel)
{
  for (const bool touch : { false, true })
  {
    for (const bool card : { false, true })
    {
      Mask2::Pointer classes;
      const auto section = SyntheticSection(classes, card, true, touch);
      std::string finding;
      const auto model = FindMedium(section.GetPointer(), &finding);
      ASSERT_TRUE(model->Found() && model->framed) << finding;
      const auto mask = SpecimenMask(section.GetPointer(), model);
      const std::string what = std::string(touch ? "the frame cuts the disc" : "the disc inside the medium") +
                               (card ? ", a gray card" : "") + "; " + finding;
      EXPECT_GE(ClassKept(mask, classes, 4), 0.995) << what;
      for (const unsigned char other : { 0, 1, 2, 3, 5 })
      {
        if (other != 5 || card)
        {
          EXPECT_LE(ClassKept(mask, classes, other), 0.002) << "class " << int(other) << ", " << what;
        }
      }
      if (card)
      {
        // Negative control: the card lies in the medium as the disc does; only its neutral color
        // tells it apart.
        EXPECT_GE(ClassKept(SpecimenMask(section.GetPointer(), model, 0.0, 180.0), classes, 5), 0.9) << what;
      }
      if (touch)
      {
        // Negative control: without the frame told apart the disc is one component with it, and
        // goes with it.
        auto unframed = std::make_shared<itk::EmbeddingMediumModel>(*model);
        unframed->framed = false;
        EXPECT_LE(ClassKept(SpecimenMask(section.GetPointer(), unframed), classes, 4), 0.5) << what;
      }
    }
  }
}

TEST(SpecimenMaskImageFilter, AllMediumSliceNoMediumAndNoModel)
{
  // A stack: the section, a slice of gel alone, the section. One model; the gel slice has no
  // specimen.
  Mask2::Pointer classes, gelClasses;
  const auto section = SyntheticSection(classes);
  const auto gel = SyntheticSection(gelClasses, false, true, false, false);
  auto stack = Volume::New();
  stack->SetRegions(itk::Size<3>{ { 240, 200, 3 } });
  stack->Allocate();
  for (itk::ImageRegionIteratorWithIndex<Volume> it(stack, stack->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const Slice::IndexType i{ { it.GetIndex()[0], it.GetIndex()[1] } };
    it.Set(it.GetIndex()[2] == 1 ? gel->GetPixel(i) : section->GetPixel(i));
  }
  const auto model = FindMedium(stack.GetPointer());
  ASSERT_TRUE(model->Found());
  const auto mask = SpecimenMask(stack.GetPointer(), model);
  EXPECT_EQ(KeptShare(mask.GetPointer(), [](const Mask3::IndexType & i) { return i[2] == 1; }), 0.0);
  for (const long z : { 0L, 2L })
  {
    EXPECT_GE(KeptShare(mask.GetPointer(),
                        [&](const Mask3::IndexType & i) {
                          return i[2] == z && classes->GetPixel({ { i[0], i[1] } }) == 4;
                        }),
              0.995);
  }

  // Tissue everywhere: the calculator finds no medium, and all of it is specimen; so without a model.
  const auto tissue = SyntheticSection(classes, false, false);
  std::string finding;
  const auto none = FindMedium(tissue.GetPointer(), &finding);
  ASSERT_FALSE(none->Found()) << finding;
  const auto all = [](const Mask2::IndexType &) { return true; };
  EXPECT_EQ(KeptShare(SpecimenMask(tissue.GetPointer(), none).GetPointer(), all), 1.0);
  EXPECT_EQ(KeptShare(SpecimenMask(tissue.GetPointer(), nullptr).GetPointer(), all), 1.0);
}

TEST(SpecimenMaskImageFilter, ThePhantomsBodyIsItsSpecimen)
{
  using Source = itk::PhotographicPhantomImageSource<Volume>;
  auto source = Source::New();
  source->SetSize({ { 160, 128, 6 } });
  source->Update();
  const auto model = FindMedium(source->GetOutput());
  ASSERT_TRUE(model->Found());
  const auto mask = SpecimenMask(source->GetOutput(), model);
  const auto * labels = source->GetLabelOutput();
  EXPECT_GE(KeptShare(mask.GetPointer(), [&](const Mask3::IndexType & i) { return labels->GetPixel(i) != 0; }), 0.995);
  EXPECT_LE(KeptShare(mask.GetPointer(), [&](const Mask3::IndexType & i) { return labels->GetPixel(i) == 0; }), 0.002);
}

TEST(SpecimenMaskImageFilter, TheSameForAnyThreadsAndStreams)
{
  Mask2::Pointer a, b, c;
  const Slice::Pointer slices[3] = { SyntheticSection(a, true, true, true),
                                     SyntheticSection(b, false, true, false, false),
                                     SyntheticSection(c, true) };
  auto stack = Volume::New();
  stack->SetRegions(itk::Size<3>{ { 240, 200, 3 } });
  stack->Allocate();
  for (itk::ImageRegionIteratorWithIndex<Volume> it(stack, stack->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    it.Set(slices[it.GetIndex()[2]]->GetPixel({ { it.GetIndex()[0], it.GetIndex()[1] } }));
  }
  const auto model = FindMedium(stack.GetPointer());
  ASSERT_TRUE(model->Found());
  const auto whole = SpecimenMask(stack.GetPointer(), model);
  EXPECT_GT(KeptShare(whole.GetPointer(), [](const Mask3::IndexType &) { return true; }), 0.1);
  for (const unsigned int units : { 1u, 3u })
  {
    auto filter = itk::SpecimenMaskImageFilter<Volume, Mask3>::New();
    filter->SetInput(stack);
    filter->SetMediumModel(model);
    filter->SetNumberOfWorkUnits(units);
    auto streamer = itk::StreamingImageFilter<Mask3, Mask3>::New();
    streamer->SetInput(filter->GetOutput());
    streamer->SetNumberOfStreamDivisions(3);
    streamer->Update();
    EXPECT_TRUE(ColorVolumeTest::BitIdentical(whole.GetPointer(), streamer->GetOutput())) << units;
  }
}

TEST(SpecimenMaskImageFilter, BadParametersNameThemselves)
{
  Mask2::Pointer classes;
  const auto section = SyntheticSection(classes);
  auto filter = itk::SpecimenMaskImageFilter<Slice>::New();
  filter->SetInput(section);
  filter->SetMinimumMediumOutline(1.5);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "SpecimenMaskImageFilter", "MinimumMediumOutline is 1.5");
  filter->SetMinimumMediumOutline(0.6);
  filter->SetMinimumChroma(std::nan(""));
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "SpecimenMaskImageFilter", "MinimumChroma is nan");
}

TEST(SpecimenMaskImageFilter, RealHalfSliceAgainstItsReferenceMask)
{
  // avf1432a_left.png: the thorax and the left arm in blue gel, the black frame, the gray card,
  // a white marker disc, frost on the gel block. The reference mask was made once without the
  // toolkit (Testing/Data/make_avf1432a_left_specimen.py) and checked by eye.
  COLORVOL_REQUIRE_DATA(path, "vhf-gel/avf1432a_left.png");
  const auto slice = ColorVolumeTest::ReadImage<Slice>(path);
  const auto reference =
    ColorVolumeTest::ReadImage<Mask2>(ColorVolumeTest::BaselineDir() + "/avf1432a_left_specimen.png");
  std::string finding;
  const auto model = FindMedium(slice.GetPointer(), &finding);
  ASSERT_TRUE(model->Found() && model->framed) << finding;
  const auto mask = SpecimenMask(slice.GetPointer(), model);
  itk::Functor::RGBToLuv<Slice::PixelType, itk::Vector<float, 3>> luv;
  // Opaque: in the specimen and not of the medium's colors (what the opacity filter keeps).
  size_t gel = 0, gelOpaque = 0, tissue = 0, tissueLost = 0, gelInMask = 0, tissueOutOfMask = 0;
  for (itk::ImageRegionConstIteratorWithIndex<Slice> it(slice, slice->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const auto p = it.Get();
    itk::Vector<float, 3> c;
    luv.Convert(&p, &c, 1);
    const double l[3] = { c[0], c[1], c[2] };
    const bool inMask = mask->GetPixel(it.GetIndex()) != 0;
    const bool opaque = inMask && !model->Contains(l);
    if (reference->GetPixel(it.GetIndex()))
    {
      ++tissue;
      tissueLost += opaque ? 0 : 1;
      tissueOutOfMask += inMask ? 0 : 1;
    }
    else
    {
      ++gel;
      gelOpaque += opaque ? 1 : 0;
      gelInMask += inMask ? 1 : 0;
    }
  }
  ASSERT_GT(tissue, 400000u);
  const double gelLeft = double(gelOpaque) / double(gel), lost = double(tissueLost) / double(tissue);
  EXPECT_LE(gelLeft, 0.01) << finding;
  EXPECT_LE(lost, 0.01) << finding;
  EXPECT_LE(double(gelInMask) / double(gel), 0.01);
  EXPECT_LE(double(tissueOutOfMask) / double(tissue), 0.005);
  std::cout << "avf1432a_left: " << 100.0 * gelLeft << "% of the non-specimen pixels left with opacity, "
            << 100.0 * lost << "% of the specimen's pixels lost\n";
  // Negative control: the medium's colors alone (no specimen mask) leave the frame, card and
  // markers opaque.
  size_t colorOnly = 0;
  for (itk::ImageRegionConstIteratorWithIndex<Slice> it(slice, slice->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const auto p = it.Get();
    itk::Vector<float, 3> c;
    luv.Convert(&p, &c, 1);
    const double l[3] = { c[0], c[1], c[2] };
    colorOnly += !reference->GetPixel(it.GetIndex()) && !model->Contains(l) ? 1 : 0;
  }
  EXPECT_GE(double(colorOnly) / double(gel), 0.05);
}
