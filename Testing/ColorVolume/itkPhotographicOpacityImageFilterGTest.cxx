/*=========================================================================
 *
 *  Tests of PhotographicOpacityImageFilter: the feature, eq. 13 and the background suppression
 *  in one filter, the same bits as the separate filters, for every transfer function.
 *
 *=========================================================================*/
#include "itkBackgroundSuppressionImageFilter.h"
#include "itkCommand.h"
#include "itkEmbeddingMediumCalculator.h"
#include "itkPhotographicOpacityImageFilter.h"
#include "itkRegionOfInterestImageFilter.h"

#include "PhotographicTestPipeline.h"

#include <algorithm>
#include <memory>
#include <utility>
#include <vector>

namespace
{
using namespace PhotographicTest;
using Opacity = itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>;

/** The separate filters: feature, eq. 13, and (when \a suppress) background suppression. */
FloatImage::Pointer
SeparateOpacity(const RGBImage * rgb,
                TF tf,
                double scale,
                double exponent,
                bool suppress,
                const itk::RGBPixel<unsigned char> & background,
                double tolerance)
{
  auto transfer = itk::OpacityTransferImageFilter<FloatImage>::New();
  transfer->SetInput(SeparateFeature(rgb, tf));
  transfer->SetScale(scale);
  transfer->SetExponent(exponent);
  transfer->Update();
  if (!suppress)
  {
    return transfer->GetOutput();
  }
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(rgb);
  auto suppression = itk::BackgroundSuppressionImageFilter<LuvImage, FloatImage>::New();
  suppression->SetLuvImage(luv->GetOutput());
  suppression->SetOpacityImage(transfer->GetOutput());
  suppression->SetBackgroundRGB(background);
  suppression->SetTolerance(tolerance);
  suppression->Update();
  return suppression->GetOutput();
}
} // namespace

TEST(PhotographicOpacityImageFilter, EveryTransferFunctionIsTheSeparateFiltersBitForBit)
{
  const auto phantom = Phantom();
  const unsigned char blue[3] = { 40, 80, 185 };
  const itk::RGBPixel<unsigned char> medium(blue);
  auto filter = Opacity::New();
  EXPECT_STREQ(filter->GetNameOfClass(), "PhotographicOpacityImageFilter");
  filter->SetInput(phantom);
  for (const TF tf : itk::PhotographicTransferFunction::All())
  {
    for (const bool suppress : { false, true })
    {
      filter->SetTransferFunction(tf);
      filter->SetScaleToDefault();
      filter->SetExponent(tf == TF::LuvGradient ? 1.2 : 1.0);
      filter->SetSuppressBackground(suppress);
      filter->SetBackgroundRGB(medium);
      filter->SetBackgroundTolerance(15.0);
      const auto ours = ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer(), 4);
      const auto separate = SeparateOpacity(phantom,
                                            tf,
                                            itk::PhotographicTransferFunction::DefaultScale(tf),
                                            tf == TF::LuvGradient ? 1.2 : 1.0,
                                            suppress,
                                            medium,
                                            15.0);
      EXPECT_TRUE(ColorVolumeTest::BitIdentical(ours.GetPointer(), separate.GetPointer()))
        << tf << " suppress " << suppress;
    }
  }
  // Much of the medium is transparent with suppression, nothing without (negative control).
  const auto zeros = [&filter](bool suppress) {
    filter->SetTransferFunction(TF::L);
    filter->SetSuppressBackground(suppress);
    filter->Update();
    const FloatImage * out = filter->GetOutput();
    size_t n = 0;
    for (size_t i = 0; i < out->GetBufferedRegion().GetNumberOfPixels(); ++i)
    {
      n += out->GetBufferPointer()[i] == 0.0f ? 1 : 0;
    }
    return n;
  };
  EXPECT_GT(zeros(true), 40u * 36 * 12 / 10);
  EXPECT_EQ(zeros(false), 0u);
}

TEST(PhotographicOpacityImageFilter, ScaleDefaultsToTheTransferFunctions)
{
  auto filter = Opacity::New();
  EXPECT_DOUBLE_EQ(filter->GetScale(), 1.0 / 40.0); // luv-grad
  filter->SetTransferFunction(TF::RGBDot18);
  EXPECT_DOUBLE_EQ(filter->GetScale(), 1.0 / 120.0);
  filter->SetTransferFunction(TF::LuvDot16);
  EXPECT_DOUBLE_EQ(filter->GetScale(), 1.0);
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetScale(0.5));
  filter->SetTransferFunction(TF::U);
  EXPECT_DOUBLE_EQ(filter->GetScale(), 0.5); // a set scale stays
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetScaleToDefault());
  EXPECT_DOUBLE_EQ(filter->GetScale(), 1.0);
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetExponent(2.0));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetBackgroundTolerance(3.0));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SuppressBackgroundOn());
  filter->SetTransferFunctionByName("rgb-dot17");
  EXPECT_EQ(filter->GetTransferFunction(), TF::RGBDot17);
  COLORVOL_EXPECT_ITK_EXCEPTION(
    filter->SetTransferFunctionByName("bogus"), "TransferFunction must be one of L, u, v, rgb-grad", "got 'bogus'");
}

TEST(PhotographicOpacityImageFilter, BadParametersThrowAtUpdate)
{
  auto filter = Opacity::New();
  filter->SetInput(Phantom());
  filter->SetScale(-1.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "Scale must be finite and >= 0, got -1");
  filter->SetScaleToDefault();
  filter->SetExponent(0.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "Exponent must be finite and > 0, got 0");
  filter->SetExponent(1.0);
  filter->SuppressBackgroundOn();
  filter->SetBackgroundTolerance(std::nan(""));
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "BackgroundTolerance (dE*uv) must be finite and >= 0");
  filter->SetBackgroundTolerance(12.0);
  filter->Update();
  EXPECT_EQ(filter->GetOutput()->GetLargestPossibleRegion().GetSize(), (itk::Size<3>{ { 40, 36, 12 } }));
}

TEST(PhotographicOpacityImageFilter, SlabBySlabIsTheWholeRegionBitForBit)
{
  // A region whose intermediates exceed MaximumIntermediateBytes is computed in slabs along the
  // last axis (here 40 slices: five slabs of 8), each with the halo its stencils need: the same
  // opacity and gradient as in one piece, for every transfer function, with and without the
  // background suppression, on 1 and 2 threads; progress ends at 1 and never starts over.
  auto source = itk::PhotographicPhantomImageSource<RGBImage>::New();
  source->SetSize({ { 40, 36, 40 } });
  source->Update();
  const RGBImage::Pointer phantom = source->GetOutput();
  const unsigned char blue[3] = { 40, 80, 185 };
  for (const TF tf : itk::PhotographicTransferFunction::All())
  {
    for (const bool suppress : { false, true })
    {
      const bool gradient = itk::PhotographicTransferFunction::UsesGradient(tf);
      const auto run = [&](itk::SizeValueType maximumBytes, unsigned int threads, unsigned int * slabs) {
        auto filter = Opacity::New();
        filter->SetInput(phantom);
        filter->SetTransferFunction(tf);
        filter->SetExponent(1.3);
        filter->SetSuppressBackground(suppress);
        filter->SetBackgroundRGB(itk::RGBPixel<unsigned char>(blue));
        filter->SetProduceGradient(gradient);
        filter->SetMaximumIntermediateBytes(maximumBytes);
        filter->SetNumberOfWorkUnits(threads);
        std::vector<float> progress;
        auto observer = itk::CStyleCommand::New();
        observer->SetClientData(&progress);
        observer->SetCallback([](itk::Object * o, const itk::EventObject &, void * data) {
          static_cast<std::vector<float> *>(data)->push_back(static_cast<itk::ProcessObject *>(o)->GetProgress());
        });
        filter->AddObserver(itk::ProgressEvent(), observer);
        filter->Update();
        *slabs = filter->GetNumberOfSlabs(filter->GetOutput()->GetRequestedRegion());
        EXPECT_FALSE(progress.empty());
        EXPECT_FLOAT_EQ(progress.empty() ? 0.0f : progress.back(), 1.0f);
        // Each slab's run adds its share: the bar never starts over (ITK's accumulator steps back
        // by up to 0.4 as worker threads report out of order, in one piece too).
        float drop = 0.0f;
        for (size_t i = 1; i < progress.size(); ++i)
        {
          drop = std::max(drop, progress[i - 1] - progress[i]);
        }
        EXPECT_LT(drop, 0.5f) << tf << " slabs " << *slabs << " threads " << threads << " suppress " << suppress;
        // Nor is it done half way through its reports (each slab taking the whole weight would be).
        EXPECT_LT(progress.empty() ? 0.0f : progress[progress.size() / 2], 0.9f) << tf << " slabs " << *slabs;
        return std::make_pair(FloatImage::Pointer(filter->GetOutput()),
                              gradient ? Opacity::GradientImageType::Pointer(filter->GetGradientOutput())
                                       : Opacity::GradientImageType::Pointer());
      };
      unsigned int slabs = 0;
      const auto whole = run(0, 2, &slabs);
      EXPECT_EQ(slabs, 1u);
      for (unsigned int threads : { 1u, 2u })
      {
        const auto pieces = run(1, threads, &slabs);
        EXPECT_EQ(slabs, 5u);
        EXPECT_TRUE(ColorVolumeTest::BitIdentical(pieces.first.GetPointer(), whole.first.GetPointer()))
          << tf << " suppress " << suppress << " threads " << threads;
        if (gradient)
        {
          EXPECT_TRUE(ColorVolumeTest::BitIdentical(pieces.second.GetPointer(), whole.second.GetPointer())) << tf;
        }
      }
    }
  }
  // Negative control: a slab computed without its halo (the filter on one slab as its own image)
  // differs from the whole's at the slab's face.
  auto slab = itk::RegionOfInterestImageFilter<RGBImage, RGBImage>::New();
  slab->SetInput(phantom);
  RGBImage::RegionType first = phantom->GetLargestPossibleRegion();
  first.SetSize(2, 8);
  slab->SetRegionOfInterest(first);
  auto alone = Opacity::New();
  alone->SetInput(slab->GetOutput());
  alone->SetTransferFunction(TF::LuvDot18);
  alone->Update();
  auto full = Opacity::New();
  full->SetInput(phantom);
  full->SetTransferFunction(TF::LuvDot18);
  full->Update();
  size_t differ = 0;
  for (itk::IndexValueType y = 0; y < 36; ++y)
  {
    for (itk::IndexValueType x = 0; x < 40; ++x)
    {
      differ += alone->GetOutput()->GetPixel({ { x, y, 7 } }) != full->GetOutput()->GetPixel({ { x, y, 7 } });
    }
  }
  EXPECT_GT(differ, 100u);
}

TEST(PhotographicOpacityImageFilter, OnePassBandsAreTheSeparateFiltersBitForBit)
{
  // The one-pass opacity walks tiles of at most 512 columns and bands of rows whose L*u*v* and
  // unit-vector rings hold about 768 KiB: 2000 voxels wide, that is four tiles of 500 columns and
  // bands of 16 rows, so 70 rows are five bands (the last a short one) and every tile's and
  // band's apron is computed again by its neighbour. One and two work units cut along y (70 rows
  // are at least 32 per unit), 13 along z. Every gradient transfer
  // function, with and without suppression, exponent 1 and not, 1 and 2 threads and four stream
  // pieces: the same bits as the separate filters, and as this filter with Fused off.
  auto source = itk::PhotographicPhantomImageSource<RGBImage>::New();
  source->SetSize({ { 2000, 70, 7 } });
  source->Update();
  const RGBImage::Pointer wide = source->GetOutput();
  const unsigned char blue[3] = { 40, 80, 185 };
  const itk::RGBPixel<unsigned char> medium(blue);
  auto filter = Opacity::New();
  filter->SetInput(wide);
  EXPECT_TRUE(filter->GetFused());
  for (const TF tf : itk::PhotographicTransferFunction::All())
  {
    if (!itk::PhotographicTransferFunction::UsesGradient(tf))
    {
      continue;
    }
    for (const bool suppress : { false, true })
    {
      const double exponent = suppress ? 1.0 : 0.7;
      filter->SetTransferFunction(tf);
      filter->SetExponent(exponent);
      filter->SetSuppressBackground(suppress);
      filter->SetBackgroundRGB(medium);
      filter->SetBackgroundTolerance(15.0);
      filter->FusedOn();
      const auto ours = ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer(), 4);
      const auto separate = SeparateOpacity(
        wide, tf, itk::PhotographicTransferFunction::DefaultScale(tf), exponent, suppress, medium, 15.0);
      EXPECT_TRUE(ColorVolumeTest::BitIdentical(ours.GetPointer(), separate.GetPointer()))
        << tf << " suppress " << suppress;
      filter->FusedOff();
      filter->UpdateLargestPossibleRegion();
      EXPECT_TRUE(ColorVolumeTest::BitIdentical(filter->GetOutput(), ours.GetPointer())) << tf;
    }
  }
  // Negative control: the one pass over a crop of 20 rows given as its own image clamps its
  // gradient at the crop's last row, where the whole image's bands read the next rows.
  auto crop = itk::RegionOfInterestImageFilter<RGBImage, RGBImage>::New();
  crop->SetInput(wide);
  RGBImage::RegionType rows = wide->GetLargestPossibleRegion();
  rows.SetSize(1, 20);
  crop->SetRegionOfInterest(rows);
  auto alone = Opacity::New();
  alone->SetInput(crop->GetOutput());
  alone->SetTransferFunction(TF::LuvDot18);
  alone->Update();
  filter->SetTransferFunction(TF::LuvDot18);
  filter->SetExponent(1.0);
  filter->SuppressBackgroundOff();
  filter->FusedOn();
  filter->UpdateLargestPossibleRegion();
  size_t differ = 0;
  for (itk::IndexValueType x = 0; x < 2000; ++x)
  {
    differ += alone->GetOutput()->GetPixel({ { x, 19, 3 } }) != filter->GetOutput()->GetPixel({ { x, 19, 3 } });
  }
  EXPECT_GT(differ, 500u);
}

TEST(PhotographicOpacityImageFilter, AMediumModelSuppressesWhatItHoldsInOnePassAndInThePipeline)
{
  // The phantom's medium found by EmbeddingMediumCalculator: the opacity is 0 exactly where the
  // model holds the voxel's L*u*v* (computed here voxel by voxel from the separate filters), in the
  // one pass (L*u*v* and RGB gradients: the ring's L*u*v* and the line's) and the pipeline alike.
  auto source = itk::PhotographicPhantomImageSource<RGBImage>::New();
  source->SetSize({ { 300, 40, 6 } });
  source->Update();
  const RGBImage::Pointer phantom = source->GetOutput();
  auto calculator = itk::EmbeddingMediumCalculator<RGBImage>::New();
  calculator->SetImage(phantom);
  calculator->Compute();
  ASSERT_TRUE(calculator->GetModel().Found()) << calculator->GetFinding();
  const auto model = std::make_shared<const itk::EmbeddingMediumModel>(calculator->GetModel());
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(phantom);
  luv->Update();
  const unsigned char white[3] = { 255, 255, 255 };
  for (const TF tf : { TF::LuvDot18, TF::RGBGradient, TF::LuvGradient })
  {
    auto expected = SeparateOpacity(phantom,
                                    tf,
                                    itk::PhotographicTransferFunction::DefaultScale(tf),
                                    1.0,
                                    false,
                                    itk::RGBPixel<unsigned char>(white),
                                    12.0);
    size_t suppressed = 0;
    for (size_t i = 0; i < expected->GetBufferedRegion().GetNumberOfPixels(); ++i)
    {
      const auto & c = luv->GetOutput()->GetBufferPointer()[i];
      const double l[3] = { c[0], c[1], c[2] };
      if (model->Contains(l) && expected->GetBufferPointer()[i] != 0.0f)
      {
        expected->GetBufferPointer()[i] = 0.0f;
        ++suppressed;
      }
    }
    EXPECT_GT(suppressed, 1000u) << tf; // negative control: the model changes the opacity
    for (const bool fused : { true, false })
    {
      auto filter = Opacity::New();
      filter->SetInput(phantom);
      filter->SetTransferFunction(tf);
      filter->SuppressBackgroundOn();
      filter->SetBackgroundRGB(itk::RGBPixel<unsigned char>(white)); // the model replaces it
      filter->SetMediumModel(model);
      filter->SetFused(fused);
      filter->Update();
      EXPECT_TRUE(ColorVolumeTest::BitIdentical(filter->GetOutput(), expected.GetPointer()))
        << tf << (fused ? " one pass" : " pipeline");
    }
  }
}

TEST(PhotographicOpacityImageFilter, AnUpdateAfterAnAbortIsAFreshFiltersBitForBit)
{
  // A pipeline user (colorvol view, a GUI's cancel button) aborts an update part-way: the filter
  // throws ProcessAborted, and the next Update() computes the whole output again, equal to a fresh
  // filter's, whether it ran in one pass or through its mini-pipeline (with the gradient output),
  // whole or slab by slab, aborted in its first or a later slab, on 1 and 2 threads. Without
  // ResetPipeline after the internal abort, the mini-pipeline's filters downstream of the one that
  // threw stayed marked as updating and the next update read their empty outputs (a crash); L's
  // component filter is a mini-pipeline of its own.
  auto source = itk::PhotographicPhantomImageSource<RGBImage>::New();
  source->SetSize({ { 40, 36, 40 } });
  source->Update();
  const RGBImage::Pointer phantom = source->GetOutput();
  struct Abort
  {
    float at;
    bool done;
  };
  for (const TF tf : { TF::LuvDot18, TF::LuvGradient, TF::L })
  {
    for (const bool fused : { true, false })
    {
      for (const itk::SizeValueType maximumBytes : { itk::SizeValueType(0), itk::SizeValueType(1) })
      {
        for (const unsigned int threads : { 1u, 2u })
        {
          const auto make = [&]() {
            auto filter = Opacity::New();
            filter->SetInput(phantom);
            filter->SetTransferFunction(tf);
            filter->SetExponent(1.3);
            filter->SetFused(fused);
            filter->SetProduceGradient(!fused && itk::PhotographicTransferFunction::UsesGradient(tf));
            filter->SetMaximumIntermediateBytes(maximumBytes);
            filter->SetNumberOfWorkUnits(threads);
            return filter;
          };
          auto fresh = make();
          fresh->Update();
          unsigned int aborts = 0;
          for (const float at : { 0.05f, 0.5f, 0.85f })
          {
            auto filter = make();
            Abort abort{ at, false };
            auto observer = itk::CStyleCommand::New();
            observer->SetClientData(&abort);
            observer->SetCallback([](itk::Object * o, const itk::EventObject &, void * data) {
              auto * a = static_cast<Abort *>(data);
              auto * p = static_cast<itk::ProcessObject *>(o);
              if (!a->done && p->GetProgress() >= a->at)
              {
                a->done = true;
                p->AbortGenerateDataOn();
              }
            });
            const unsigned long tag = filter->AddObserver(itk::ProgressEvent(), observer);
            bool aborted = false;
            try
            {
              filter->Update();
            }
            catch (const itk::ProcessAborted &)
            {
              aborted = true;
            }
            filter->RemoveObserver(tag);
            const std::string what = std::string(itk::PhotographicTransferFunction::Name(tf)) +
                                     (fused ? " fused" : "") + " slabs " +
                                     std::to_string(filter->GetNumberOfSlabs(phantom->GetLargestPossibleRegion())) +
                                     " at " + std::to_string(at) + " threads " + std::to_string(threads);
            aborts += aborted ? 1 : 0; // an abort set by a last progress report finds the work done
            EXPECT_NO_THROW(filter->Update()) << what;
            EXPECT_TRUE(ColorVolumeTest::BitIdentical(filter->GetOutput(), fresh->GetOutput())) << what;
            if (filter->GetProduceGradient())
            {
              EXPECT_TRUE(ColorVolumeTest::BitIdentical(filter->GetGradientOutput(), fresh->GetGradientOutput()))
                << what;
            }
          }
          EXPECT_GE(aborts, 1u) << itk::PhotographicTransferFunction::Name(tf) << " fused " << fused << " threads "
                                << threads;
        }
      }
    }
  }
}
