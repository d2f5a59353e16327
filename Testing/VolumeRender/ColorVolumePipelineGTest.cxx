/*=========================================================================
 *
 *  The whole pipeline, slices to picture, on hard inputs: no NaN anywhere, every filter refuses
 *  an empty input at Update(), non-finite float input adds no edge.
 *
 *=========================================================================*/
#include "itkColorDistanceGradientFilter.h"
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkComponentOpacityImageFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkLuvToRGBImageFilter.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkVectorMagnitudeImageFilter.h"

#include "ColorVolumeTestHelpers.h"
#include "RayCastTestHelpers.h"

#include <cmath>
#include <limits>

using namespace RayCastTest;

namespace
{
/** The whole pipeline on a hard input: RGB -> L*u*v* -> color distance gradient -> eq. 18 (or,
 * with \a eq18 false, the gradient magnitude, eq. 15) -> opacity transfer (scale 1/40) -> ray
 * caster (shading on) with the input's color. */
template <typename TComponent>
OutImage::Pointer
RenderThroughThePipeline(const itk::Image<itk::RGBPixel<TComponent>, 3> * rgb, double colorScale, bool eq18 = true)
{
  using RGBImage = itk::Image<itk::RGBPixel<TComponent>, 3>;
  using LuvImage = itk::Image<itk::Vector<float, 3>, 3>;
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(rgb);
  auto gradient = itk::ColorDistanceGradientFilter<LuvImage, LuvImage>::New();
  gradient->SetInput(luv->GetOutput());
  auto dot = itk::GradientDotOpacityFilter<LuvImage, AlphaImage>::New();
  dot->SetInput(gradient->GetOutput());
  auto magnitude = itk::VectorMagnitudeImageFilter<LuvImage, AlphaImage>::New();
  magnitude->SetInput(gradient->GetOutput());
  auto transfer = itk::OpacityTransferImageFilter<AlphaImage>::New();
  if (eq18)
  {
    transfer->SetInput(dot->GetOutput());
  }
  else
  {
    transfer->SetInput(magnitude->GetOutput());
  }
  transfer->SetScale(1.0 / 40.0);
  transfer->Update();
  // The caster's color input: the same voxels as float in [0, 1] (NaN and Inf kept as they are).
  auto color = ColorImage::New();
  color->SetRegions(rgb->GetLargestPossibleRegion());
  color->Allocate();
  const size_t n = rgb->GetLargestPossibleRegion().GetNumberOfPixels();
  for (size_t i = 0; i < n; ++i)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      color->GetBufferPointer()[i][c] = static_cast<float>(double(rgb->GetBufferPointer()[i][c]) * colorScale);
    }
  }
  auto caster = Caster::New();
  caster->SetColorImage(color);
  caster->SetOpacityImage(transfer->GetOutput());
  caster->SetOutputSize({ { 32, 32 } });
  caster->SetViewDirection(V(0.3, 1, -0.2));
  caster->Update();
  OutImage::Pointer out = caster->GetOutput();
  out->DisconnectPipeline();
  return out;
}

/** Largest alpha of a rendering, after checking every value is finite and in [0, 1]. */
float
CheckedMaxAlpha(const OutImage * image, const std::string & what)
{
  EXPECT_TRUE(AllFinite(image)) << what;
  float most = 0;
  const RGBAF * p = image->GetBufferPointer();
  for (size_t i = 0; i < image->GetBufferedRegion().GetNumberOfPixels(); ++i)
  {
    for (int c = 0; c < 4; ++c)
    {
      EXPECT_GE(p[i][c], 0.0f) << what;
      EXPECT_LE(p[i][c], 1.0f + 1e-6f) << what;
    }
    most = std::max(most, p[i][3]);
  }
  return most;
}
} // namespace

TEST(ColorVolumePipeline, HardInputsRenderWithoutNaNAndAsDocumented)
{
  using RGB8 = itk::RGBPixel<unsigned char>;
  using RGB16 = itk::RGBPixel<unsigned short>;
  using RGBFloat = itk::RGBPixel<float>;
  const itk::Size<3> size{ { 12, 10, 8 } };
  const auto uniform = [](unsigned char v) {
    return [v](const itk::Index<3> &) {
      RGB8 p;
      p.Fill(v);
      return p;
    };
  };
  // Uniform volumes have no color gradient: eq. 18 is 0 everywhere and the rendering is empty.
  for (const unsigned char v : { 0, 255 })
  {
    auto image = ColorVolumeTest::MakeImage<RGB8, 3>(size, uniform(v));
    EXPECT_EQ(
      CheckedMaxAlpha(RenderThroughThePipeline(image.GetPointer(), 1.0 / 255.0), "uniform " + std::to_string(v)), 0.0f)
      << "uniform " << int(v);
  }
  // One non-black voxel in black. Eq. 18: its six neighbours have gradients, each along one axis,
  // but none of them has a neighbour with a gradient, so (documented) nothing is opaque. The
  // gradient magnitude (eq. 15) makes the voxel's neighbourhood opaque: something is drawn, and
  // the corner pixels (rays far from it) stay empty.
  {
    auto image = ColorVolumeTest::MakeImage<RGB8, 3>(size, [](const itk::Index<3> & i) {
      RGB8 p;
      p.Fill(0);
      if (i[0] == 6 && i[1] == 5 && i[2] == 4)
      {
        p.Set(255, 200, 40);
      }
      return p;
    });
    EXPECT_EQ(CheckedMaxAlpha(RenderThroughThePipeline(image.GetPointer(), 1.0 / 255.0), "single voxel, eq. 18"), 0.0f);
    const auto out = RenderThroughThePipeline(image.GetPointer(), 1.0 / 255.0, false);
    EXPECT_GT(CheckedMaxAlpha(out, "single voxel, eq. 15"), 0.0f);
    EXPECT_EQ(out->GetPixel({ { 0, 0 } })[3], 0.0f);
    EXPECT_EQ(out->GetPixel({ { 31, 31 } })[3], 0.0f);
  }
  // 16-bit extremes: a checkerboard of 0 and 65535 (the largest dE*uv steps there are).
  {
    auto image = ColorVolumeTest::MakeImage<RGB16, 3>(size, [](const itk::Index<3> & i) {
      RGB16 p;
      p.Fill(((i[0] + i[1] + i[2]) % 2) ? 65535 : 0);
      return p;
    });
    EXPECT_GT(CheckedMaxAlpha(RenderThroughThePipeline(image.GetPointer(), 1.0 / 65535.0).GetPointer(), "16-bit"),
              0.0f);
  }
  // NaN and Inf in float input: read as documented (NaN as 0, +-Inf saturating), never NaN out.
  {
    auto image = ColorVolumeTest::MakeImage<RGBFloat, 3>(size, [](const itk::Index<3> & i) {
      RGBFloat p;
      p.Set(0.2f, 0.5f, 0.7f);
      if ((i[0] + 2 * i[1] + 3 * i[2]) % 7 == 0)
      {
        p.Set(std::numeric_limits<float>::quiet_NaN(),
              std::numeric_limits<float>::infinity(),
              -std::numeric_limits<float>::infinity());
      }
      return p;
    });
    CheckedMaxAlpha(RenderThroughThePipeline(image.GetPointer(), 1.0).GetPointer(), "NaN/Inf float input");
  }
}

TEST(ColorVolumePipeline, EveryFilterRefusesAnEmptyInputAtUpdate)
{
  // An empty input (a zero-size axis) throws at Update(), naming the filter and the size, instead
  // of returning an empty image. (An empty requested region of a non-empty input is ITK's no-op by
  // design, see ColorVolumeDetail::VerifyInputNotEmpty; the negative control below shows it.)
  using RGB8 = itk::RGBPixel<unsigned char>;
  using RGBImage = itk::Image<RGB8, 3>;
  using GradientImage = itk::Image<itk::CovariantVector<float, 3>, 3>;
  using Luv = itk::RGBToLuvImageFilter<RGBImage, ColorImage>;
  using Gradient = itk::ColorDistanceGradientFilter<ColorImage, GradientImage>;
  using Dot = itk::GradientDotOpacityFilter<GradientImage, AlphaImage>;
  using Transfer = itk::OpacityTransferImageFilter<AlphaImage, AlphaImage>;
  const auto emptyImage = [](auto image) {
    image->SetRegions(itk::Size<3>{ { 8, 0, 4 } });
    image->Allocate();
    return image;
  };
  const auto expectEmptyInput = [](auto filter, auto input, const char * name) {
    filter->SetInput(input);
    COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), name, "the input is empty (size [8, 0, 4])");
  };
  expectEmptyInput(Luv::New(), emptyImage(RGBImage::New()), "RGBToLuvImageFilter");
  expectEmptyInput(Gradient::New(), emptyImage(ColorImage::New()), "ColorDistanceGradientFilter");
  expectEmptyInput(Dot::New(), emptyImage(GradientImage::New()), "GradientDotOpacityFilter");
  expectEmptyInput(Transfer::New(), emptyImage(AlphaImage::New()), "OpacityTransferImageFilter");

  // Negative controls on a non-empty volume: the whole pipeline runs, and an empty request of its
  // output computes nothing and throws nothing (ITK's semantics).
  const itk::Size<3> size{ { 6, 5, 4 } };
  auto image = ColorVolumeTest::MakeImage<RGB8, 3>(size, [](const itk::Index<3> & i) {
    RGB8 p;
    p.Set(static_cast<unsigned char>(40 * i[0]), static_cast<unsigned char>(50 * i[1]), 90);
    return p;
  });
  auto luv = Luv::New();
  luv->SetInput(image);
  auto gradient = Gradient::New();
  gradient->SetInput(luv->GetOutput());
  auto dot = Dot::New();
  dot->SetInput(gradient->GetOutput());
  auto transfer = Transfer::New();
  transfer->SetInput(dot->GetOutput());
  transfer->UpdateOutputInformation();
  transfer->GetOutput()->SetRequestedRegion(itk::ImageRegion<3>({ { 1, 1, 1 } }, { { 2, 0, 2 } }));
  EXPECT_NO_THROW(transfer->GetOutput()->Update());
  EXPECT_NO_THROW(transfer->UpdateLargestPossibleRegion());
  EXPECT_EQ(transfer->GetOutput()->GetBufferedRegion().GetSize(), size);

  // The caster: an empty color volume, and the parameters not covered elsewhere.
  auto emptyColor = ColorImage::New();
  emptyColor->SetRegions(itk::Size<3>{ { 0, 4, 4 } });
  emptyColor->Allocate();
  auto emptyAlpha = AlphaImage::New();
  emptyAlpha->SetRegions(itk::Size<3>{ { 0, 4, 4 } });
  emptyAlpha->Allocate();
  auto caster = Caster::New();
  caster->SetColorImage(emptyColor);
  caster->SetOpacityImage(emptyAlpha);
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "ColorVolumeRayCastImageFilter", "color image is empty", "[0, 4, 4]");
  caster->SetColorImage(luv->GetOutput());
  caster->SetOpacityImage(transfer->GetOutput());
  caster->SetOutputSize({ { 8, 8 } });
  caster->SetSampleDistance(1e-5);
  COLORVOL_EXPECT_ITK_EXCEPTION(
    caster->Update(), "ColorVolumeRayCastImageFilter", "SampleDistance 1e-05 mm is more than 1024 samples per voxel");
  caster->SetSampleDistance(std::numeric_limits<double>::quiet_NaN());
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "SampleDistance", "out of range: nan");
  caster->SetSampleDistance(0.0);
  caster->SetEarlyRayTerminationThreshold(0.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "EarlyRayTerminationThreshold", "out of range: 0");
  caster->SetEarlyRayTerminationThreshold(0.99);
  caster->SetZoom(std::numeric_limits<double>::infinity());
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "Zoom (> 0) is out of range: inf");
  caster->SetZoom(1.0);
  caster->SetHeadlight(false);
  caster->SetLightDirection(V(0, 0, 0));
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "LightDirection must be a finite, non-zero vector");
  caster->SetHeadlight(true);
  itk::Point<double, 3> lo, hi;
  lo.Fill(100.0);
  hi.Fill(120.0);
  caster->SetCropBox(lo, hi);
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "ColorVolumeRayCastImageFilter", "crop box from [100, 100, 100]");
  caster->RemoveCrop();
  caster->SetOutputSize({ { 0, 8 } });
  COLORVOL_EXPECT_ITK_EXCEPTION(caster->Update(), "OutputSize must be non-zero, got [0, 8]");
  caster->SetOutputSize({ { 8, 8 } });
  EXPECT_NO_THROW(caster->Update()); // negative control: the same caster renders once the parameters are sane
}

TEST(ColorVolumePipeline, NonFiniteFloatInputAddsNoEdgeAndNoNaN)
{
  // The toolkit's policy for non-finite values (a non-finite value carries no information): RGB to
  // L*u*v* reads NaN as 0 and saturates Inf at 2^20; the gradient counts a non-finite difference as
  // 0; the opacity transfer maps NaN to 0. Float RGB straight into the gradient filter: the NaN
  // voxel adds no edge, so its neighbours' gradients are exactly those of the volume without it.
  using FloatRGBImage = itk::Image<itk::RGBPixel<float>, 3>;
  using Gradient = itk::ColorDistanceGradientFilter<FloatRGBImage, itk::Image<itk::CovariantVector<float, 3>, 3>>;
  const itk::Size<3> size{ { 7, 6, 5 } };
  const auto ramp = [](const itk::Index<3> & i) {
    itk::RGBPixel<float> p;
    p.Set(0.1f * i[0], 0.05f * (i[0] + 2 * i[1] + 3 * i[2]), 0.2f);
    return p;
  };
  auto clean = ColorVolumeTest::MakeImage<itk::RGBPixel<float>, 3>(size, ramp);
  for (const float bad : { std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity() })
  {
    auto dirty = ColorVolumeTest::DeepCopy(clean.GetPointer());
    itk::RGBPixel<float> p = dirty->GetPixel({ { 3, 3, 2 } });
    p[1] = bad;
    dirty->SetPixel({ { 3, 3, 2 } }, p);
    auto g = Gradient::New();
    g->SetInput(dirty);
    g->Update();
    auto reference = Gradient::New();
    reference->SetInput(clean);
    reference->Update();
    itk::ImageRegionConstIteratorWithIndex<Gradient::OutputImageType> it(g->GetOutput(),
                                                                         g->GetOutput()->GetLargestPossibleRegion());
    unsigned int changed = 0;
    for (; !it.IsAtEnd(); ++it)
    {
      for (unsigned int k = 0; k < 3; ++k)
      {
        const float v = it.Get()[k];
        ASSERT_TRUE(std::isfinite(v)) << it.GetIndex();
        const float r = reference->GetOutput()->GetPixel(it.GetIndex())[k];
        // Only the NaN voxel's six neighbours differ: there the green difference counts 0.
        changed += (v != r) ? 1 : 0;
        EXPECT_LE(v, r + 1e-6f) << it.GetIndex();
      }
    }
    EXPECT_EQ(changed, 6u) << "bad value " << bad;
  }
}
