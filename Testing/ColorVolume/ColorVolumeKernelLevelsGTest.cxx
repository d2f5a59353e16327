/*=========================================================================
 *
 *  Every hand-vectorised or dispatched kernel on every instruction-set level this CPU has: the
 *  L*u*v* conversion, the color distance gradient, the gradient dot products, the ray caster and
 *  the phantom source give the same bits on the baseline, AVX2 and AVX-512 (with and without VBMI).
 *
 *=========================================================================*/
#include "itkColorDistanceGradientFilter.h"
#include "itkColorVolumeMath.h"
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkLuvToRGBImageFilter.h"
#include "itkRGBToLuvImageFilter.h"

#include "ColorVolumeTestHelpers.h"
#include "LuvTestHelpers.h"
#include "RayCastTestHelpers.h"

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <utility>

using namespace LuvTest;

TEST(ColorVolumeKernelLevels, LuvConversion)
{
  // The kernel is dispatched at run time (baseline SSE2, AVX2, AVX-512); with the multiply-adds
  // fused explicitly (std::fma) and no other contraction every level must give the same bits, on
  // all 2^24 8-bit colors (float and double output; sRGB, and a profile that takes the general
  // path with saturation), on 16-bit input and on float input (extreme values included). One
  // exception: 8-bit
  // input to float output under a bounded profile takes FastCbrtUnit on AVX-512 (FastCbrt below
  // it), so there AVX2 must match the baseline, and both AVX-512 kernels (with and without VBMI)
  // must match each other; each level's accuracy is AllEightBitColorsAccuracy's.
  namespace M = itk::ColorVolumeMath;
  std::cout << "supported: " << M::InstructionSetName(M::GetSupportedInstructionSet()) << std::endl;
  std::vector<RGB8> in(1u << 24);
  for (unsigned int i = 0; i < (1u << 24); ++i)
  {
    in[i][0] = static_cast<unsigned char>(i & 255);
    in[i][1] = static_cast<unsigned char>((i >> 8) & 255);
    in[i][2] = static_cast<unsigned char>(i >> 16);
  }
  std::vector<RGBF> inF(1u << 16);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> wide(-2.0f, 3.0f);
  for (auto & p : inF)
  {
    p.Set(wide(rng), wide(rng), wide(rng));
  }
  inF[0].Set(1e30f, -1e30f, std::numeric_limits<float>::denorm_min());
  inF[1].Set(std::numeric_limits<float>::quiet_NaN(), 0.0f, std::numeric_limits<float>::infinity());
  std::vector<RGB16> in16(1u << 16);
  std::uniform_int_distribution<unsigned int> code16(0, 65535);
  for (auto & p : in16)
  {
    p.Set(code16(rng), code16(rng), code16(rng));
  }
  itk::Functor::RGBToLuv<RGB8, LuvF> unbounded;
  unbounded.SetProfile(UnboundedProfile());
  ASSERT_FALSE(unbounded.IsBounded());
  const auto convert = [&](M::InstructionSet level, auto & outF, auto & outD, auto & outFF, auto & outU, auto & out16) {
    M::SetInstructionSetLimit(level);
    itk::Functor::RGBToLuv<RGB16, LuvF>().Convert(in16.data(), out16.data(), in16.size());
    itk::Functor::RGBToLuv<RGB8, LuvF>().Convert(in.data(), outF.data(), in.size());
    itk::Functor::RGBToLuv<RGB8, LuvD>().Convert(in.data(), outD.data(), in.size());
    itk::Functor::RGBToLuv<RGBF, LuvF>().Convert(inF.data(), outFF.data(), inF.size());
    unbounded.Convert(in.data(), outU.data(), in.size());
    M::SetInstructionSetLimit(M::InstructionSet::AVX512);
  };
  std::vector<LuvF> baseF(in.size()), levelF(in.size());
  std::vector<LuvD> baseD(in.size()), levelD(in.size());
  std::vector<LuvF> baseFF(inF.size()), levelFF(inF.size());
  std::vector<LuvF> baseU(in.size()), levelU(in.size());
  std::vector<LuvF> base16(in16.size()), level16(in16.size());
  convert(M::InstructionSet::Baseline, baseF, baseD, baseFF, baseU, base16);
  // The 8-bit float results of the CPU's own level, which runs and pieces are compared with.
  std::vector<LuvF> ownF(in.size());
  itk::Functor::RGBToLuv<RGB8, LuvF>().Convert(in.data(), ownF.data(), in.size());
  size_t differing = 0;
  for (size_t i = 0; i < in.size(); ++i)
  {
    differing += std::memcmp(&ownF[i], &baseF[i], sizeof(LuvF)) != 0 ? 1 : 0;
  }
  std::cout << differing << " of 2^24 colors differ in some bit between the baseline and "
            << M::InstructionSetName(M::GetInstructionSet()) << std::endl;
  // AVX-512 twice: with the VBMI kernel where the CPU has VBMI, and with the plain AVX-512 one.
  const bool hasVBMI = M::UseAVX512VBMI();
  std::cout << "AVX-512 VBMI: " << (hasVBMI ? "yes" : "no") << std::endl;
  for (const auto & [level, vbmi] : { std::pair{ M::InstructionSet::AVX2, false },
                                      std::pair{ M::InstructionSet::AVX512, false },
                                      std::pair{ M::InstructionSet::AVX512, true } })
  {
    if (static_cast<int>(level) > static_cast<int>(M::GetSupportedInstructionSet()))
    {
      std::cout << M::InstructionSetName(level) << " not supported here, not compared" << std::endl;
      continue;
    }
    if (vbmi && !hasVBMI)
    {
      std::cout << "no AVX-512 VBMI here: its kernel is not compared" << std::endl;
      continue;
    }
    M::SetAVX512VBMIAllowed(vbmi);
    const std::string name = std::string(M::InstructionSetName(level)) + (vbmi ? " with VBMI" : "");
    convert(level, levelF, levelD, levelFF, levelU, level16);
    M::SetAVX512VBMIAllowed(true);
    const auto & sameF = level == M::InstructionSet::AVX512 ? ownF : baseF;
    EXPECT_EQ(0, std::memcmp(sameF.data(), levelF.data(), sameF.size() * sizeof(LuvF))) << name;
    EXPECT_EQ(0, std::memcmp(baseD.data(), levelD.data(), baseD.size() * sizeof(LuvD))) << name;
    EXPECT_EQ(0, std::memcmp(baseFF.data(), levelFF.data(), baseFF.size() * sizeof(LuvF))) << name;
    EXPECT_EQ(0, std::memcmp(baseU.data(), levelU.data(), baseU.size() * sizeof(LuvF))) << name;
    EXPECT_EQ(0, std::memcmp(base16.data(), level16.data(), base16.size() * sizeof(LuvF))) << name;
  }
  // Runs of every length from 1 to 999 at every alignment (the AVX-512 kernels convert 32 or 64
  // pixels per step and leave the rest to the portable loop) give the same bits as one whole run.
  std::vector<LuvF> pieces(in.size());
  const itk::Functor::RGBToLuv<RGB8, LuvF> functor;
  for (size_t start = 0, length = 1; start < in.size(); start += length, length = length % 999 + 1)
  {
    const size_t m = std::min(length, in.size() - start);
    functor.Convert(in.data() + start, pieces.data() + start, m);
  }
  EXPECT_EQ(0, std::memcmp(ownF.data(), pieces.data(), ownF.size() * sizeof(LuvF)));
  // The same with streaming stores (for outputs beyond the caches): runs of 256 pixels and more
  // start with up to 15 pixels of the portable loop, up to the first whole 64-byte line, and the
  // pieces' starts take every alignment; with and without VBMI.
  for (const bool vbmi : { true, false })
  {
    M::SetAVX512VBMIAllowed(vbmi);
    itk::Functor::RGBToLuv<RGB8, LuvF> streaming;
    streaming.SetStreamingStores(true);
    std::fill(pieces.begin(), pieces.end(), LuvF(-1.0f));
    for (size_t start = 0, length = 200; start < in.size(); start += length, length = length % 1999 + 7)
    {
      const size_t m = std::min(length, in.size() - start);
      streaming.Convert(in.data() + start, pieces.data() + start, m);
    }
    EXPECT_EQ(0, std::memcmp(ownF.data(), pieces.data(), ownF.size() * sizeof(LuvF))) << "VBMI " << vbmi;
  }
  M::SetAVX512VBMIAllowed(true);
  // Float input, sRGB, a gamma curve and a profile whose quotients saturate (all through the curve
  // table; on AVX-512 ConvertFloatAVX512, whose curve line leaves the values the table does not
  // cover, such as 1e30, to FastPow): the baseline's bits on every level, in pieces of every length
  // and alignment, and with streaming stores.
  {
    itk::Functor::RGBToLuv<RGBF, LuvF> gamma, general;
    gamma.SetProfile(itk::ColorProfile::NTSC1953(2.2));
    general.SetProfile(UnboundedProfile());
    std::vector<RGBF> floats(1u << 18);
    std::uniform_real_distribution<float> unit(-0.1f, 1.2f);
    for (auto & p : floats)
    {
      p.Set(unit(rng), unit(rng), unit(rng));
    }
    for (size_t i = 0; i < 40; ++i)
    {
      floats[i * 997][i % 3] = i % 2 ? 1e30f : std::numeric_limits<float>::quiet_NaN();
    }
    for (const int profile : { 0, 1, 2 })
    {
      const char * const profileName[] = { "sRGB", "gamma", "saturating" };
      itk::Functor::RGBToLuv<RGBF, LuvF> functor;
      if (profile > 0)
      {
        functor = profile == 1 ? gamma : general;
      }
      std::vector<LuvF> base(floats.size()), level(floats.size()), own(floats.size());
      M::SetInstructionSetLimit(M::InstructionSet::Baseline);
      functor.Convert(floats.data(), base.data(), floats.size());
      M::SetInstructionSetLimit(M::InstructionSet::AVX512);
      functor.Convert(floats.data(), own.data(), floats.size());
      EXPECT_EQ(0, std::memcmp(base.data(), own.data(), base.size() * sizeof(LuvF)))
        << profileName[profile] << " on " << M::InstructionSetName(M::GetInstructionSet());
      if (profile == 2)
      {
        // The saturating profile reaches its clamp: u* = L* times the largest quotient.
        const float qmax = static_cast<float>(13.0 * itk::Functor::RGBToLuv<RGBF, LuvF>::ChromaticitySaturation);
        size_t saturated = 0;
        for (const LuvF & luv : base)
        {
          const bool clamped = std::fabs(luv[1]) == luv[0] * qmax || std::fabs(luv[2]) == luv[0] * qmax;
          saturated += luv[0] > 0.0f && clamped ? 1 : 0;
        }
        EXPECT_GT(saturated, 0u);
        std::cout << saturated << " pixels of the saturating profile at the quotients' clamp" << std::endl;
      }
      for (const bool streaming : { false, true })
      {
        functor.SetStreamingStores(streaming);
        std::fill(level.begin(), level.end(), LuvF(-1.0f));
        for (size_t start = 0, length = 1; start < floats.size(); start += length, length = length % 1999 + 7)
        {
          const size_t m = std::min(length, floats.size() - start);
          functor.Convert(floats.data() + start, level.data() + start, m);
        }
        EXPECT_EQ(0, std::memcmp(base.data(), level.data(), base.size() * sizeof(LuvF)))
          << profileName[profile] << " in pieces, streaming " << streaming;
      }
    }
  }
  // Negative control: the comparison sees a one-ulp change.
  levelF = baseF;
  levelF[12345][1] = std::nextafter(levelF[12345][1], 1e9f);
  EXPECT_NE(0, std::memcmp(baseF.data(), levelF.data(), baseF.size() * sizeof(LuvF)));
}

namespace
{
/** Baseline, AVX2 and AVX-512 (on AVX-512 a separate kernel on interleaved pixels, with and
 * without the weight and spacing multiplies, with streaming stores for an output beyond 32 MB)
 * must give the same bits, on lines that are not a multiple of 16 long and with non-finite and
 * huge values that take the zeroing and saturating branches. */
void
ExpectEveryInstructionSetGivesTheSameBits3D(const itk::Size<3> & size, bool weighted, bool spacing)
{
  namespace M = itk::ColorVolumeMath;
  using ImageType = itk::Image<LuvF, 3>;
  auto image = ImageType::New();
  image->SetRegions(size);
  image->Allocate();
  if (spacing)
  {
    image->SetSpacing(ImageType::SpacingType(std::vector<double>{ 0.33, 1.0, 1.5 }.data()));
  }
  uint32_t state = 12345u;
  const auto next = [&state]() {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 24);
  };
  LuvF * p = image->GetBufferPointer();
  const size_t count = image->GetBufferedRegion().GetNumberOfPixels();
  for (size_t i = 0; i < count; ++i)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      p[i][c] = 200.0f * next() - 100.0f;
    }
  }
  // Voxel (x, y, z), wrapped into the image.
  const auto at = [&](size_t x, size_t y, size_t z) -> LuvF & {
    return p[((z % size[2]) * size[1] + (y % size[1])) * size[0] + (x % size[0])];
  };
  at(20, 5, 0)[0] = std::numeric_limits<float>::quiet_NaN();
  at(30, 7, 4)[1] = std::numeric_limits<float>::infinity();
  at(17, 9, 6)[2] = 3.0e38f;
  at(19, 9, 6)[2] = -3.0e38f;
  // On the clamped ends of lines, too.
  at(0, 3, 2)[1] = -std::numeric_limits<float>::infinity();
  at(size[0] - 1, 4, 3)[0] = std::numeric_limits<float>::quiet_NaN();
  at(size[0] - 1, 2, 1)[2] = 3.0e38f;
  const auto run = [&](M::InstructionSet level) {
    M::SetInstructionSetLimit(level);
    auto filter = itk::ColorDistanceGradientFilter<ImageType>::New();
    filter->SetInput(image);
    if (weighted)
    {
      typename itk::ColorDistanceGradientFilter<ImageType>::WeightsType weights;
      weights[0] = 1.0;
      weights[1] = 0.5;
      weights[2] = 2.0;
      filter->SetChannelWeights(weights);
    }
    filter->SetUseImageSpacing(spacing);
    filter->Update();
    M::SetInstructionSetLimit(M::InstructionSet::AVX512);
    itk::SmartPointer<std::remove_pointer_t<decltype(filter->GetOutput())>> out = filter->GetOutput();
    out->DisconnectPipeline();
    return out;
  };
  const auto reference = run(M::InstructionSet::Baseline);
  const size_t bytes = count * sizeof(LuvF);
  for (const auto level : { M::InstructionSet::AVX2, M::InstructionSet::AVX512 })
  {
    if (static_cast<int>(level) > static_cast<int>(M::GetSupportedInstructionSet()))
    {
      std::cout << "this CPU has no " << M::InstructionSetName(level) << std::endl;
      continue;
    }
    const auto result = run(level);
    EXPECT_EQ(std::memcmp(result->GetBufferPointer(), reference->GetBufferPointer(), bytes), 0)
      << M::InstructionSetName(level) << " size " << size << " weighted " << weighted << " spacing " << spacing;
    for (size_t i = 0; i < count; ++i)
    {
      ASSERT_TRUE(std::isfinite(result->GetBufferPointer()[i][0]) && std::isfinite(result->GetBufferPointer()[i][1]) &&
                  std::isfinite(result->GetBufferPointer()[i][2]))
        << i;
    }
  }
  // Negative control: one changed voxel changes the bits.
  at(26, 10, 5)[0] += 1.0f;
  const auto changed = run(M::GetSupportedInstructionSet());
  EXPECT_NE(std::memcmp(changed->GetBufferPointer(), reference->GetBufferPointer(), bytes), 0);
}
} // namespace

TEST(ColorVolumeKernelLevels, ColorDistanceGradient)
{
  ExpectEveryInstructionSetGivesTheSameBits3D(itk::Size<3>{ { 53, 19, 11 } }, true, false);
  ExpectEveryInstructionSetGivesTheSameBits3D(itk::Size<3>{ { 53, 19, 11 } }, false, false);
  ExpectEveryInstructionSetGivesTheSameBits3D(itk::Size<3>{ { 53, 19, 11 } }, false, true);
  // Lines shorter than a block, of one block, and one block and a voxel (AVX-512 covers a line of
  // at least 16 voxels with blocks, the clamped ends inside them).
  ExpectEveryInstructionSetGivesTheSameBits3D(itk::Size<3>{ { 15, 7, 5 } }, false, false);
  ExpectEveryInstructionSetGivesTheSameBits3D(itk::Size<3>{ { 16, 7, 5 } }, true, false);
  ExpectEveryInstructionSetGivesTheSameBits3D(itk::Size<3>{ { 17, 7, 5 } }, false, true);
  // 36 MB of output: streaming stores.
  ExpectEveryInstructionSetGivesTheSameBits3D(itk::Size<3>{ { 211, 150, 96 } }, false, false);
  // 40 MB with lines of 1200 voxels: streamed in two chunks per line (1024 and 176).
  ExpectEveryInstructionSetGivesTheSameBits3D(itk::Size<3>{ { 1200, 40, 70 } }, false, false);
}

namespace
{
namespace M = itk::ColorVolumeMath;

/** Runs \a run on every instruction-set level this CPU supports, baseline first, and restores the
 * limit; returns how many levels ran. */
template <typename TRun>
int
ForEachSupportedLevel(const TRun & run)
{
  int levels = 0;
  for (const auto level : { M::InstructionSet::Baseline, M::InstructionSet::AVX2, M::InstructionSet::AVX512 })
  {
    if (static_cast<int>(level) > static_cast<int>(M::GetSupportedInstructionSet()))
    {
      std::cout << "this CPU has no " << M::InstructionSetName(level) << std::endl;
      continue;
    }
    M::SetInstructionSetLimit(level);
    run(level);
    M::SetInstructionSetLimit(M::InstructionSet::AVX512);
    ++levels;
  }
  return levels;
}

template <typename TImage>
typename TImage::Pointer
RunAndDisconnect(itk::ImageSource<TImage> * filter)
{
  filter->Modified();
  filter->Update();
  typename TImage::Pointer out = filter->GetOutput();
  out->DisconnectPipeline();
  return out;
}
} // namespace

TEST(ColorVolumeKernelLevels, GradientDotProducts)
{
  // Gradients of a random color volume with a zero run, non-finite values and huge magnitudes,
  // on lines that are not a multiple of the vector width.
  using LuvImage = itk::Image<LuvF, 3>;
  using GradientImage = itk::Image<itk::Vector<float, 3>, 3>;
  using DotImage = itk::Image<float, 3>;
  auto luv = LuvImage::New();
  luv->SetRegions(itk::Size<3>{ { 37, 13, 9 } });
  luv->Allocate();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-100.0f, 100.0f);
  LuvF * p = luv->GetBufferPointer();
  const size_t count = luv->GetBufferedRegion().GetNumberOfPixels();
  for (size_t i = 0; i < count; ++i)
  {
    p[i][0] = i % 97 < 20 ? 50.0f : u(rng); // a flat run: zero gradients
    p[i][1] = u(rng);
    p[i][2] = u(rng);
  }
  p[1000][1] = std::numeric_limits<float>::infinity();
  p[2001][2] = 3.0e38f;
  auto gradient = itk::ColorDistanceGradientFilter<LuvImage, GradientImage>::New();
  gradient->SetInput(luv);
  gradient->Update();
  const GradientImage::Pointer g = gradient->GetOutput();
  using Mode = itk::GradientDotOpacityFilterEnums::Mode;
  for (const Mode mode : { Mode::AngularDifference, Mode::WeightedAngularDifference, Mode::WeightedAlignment })
  {
    auto dot = itk::GradientDotOpacityFilter<GradientImage, DotImage>::New();
    dot->SetInput(g);
    dot->SetMode(mode);
    DotImage::Pointer baseline;
    const int levels = ForEachSupportedLevel([&](M::InstructionSet level) {
      const auto out = RunAndDisconnect<DotImage>(dot);
      if (!baseline)
      {
        baseline = out;
        size_t nonZero = 0;
        for (size_t i = 0; i < count; ++i)
        {
          ASSERT_TRUE(std::isfinite(out->GetBufferPointer()[i])) << i;
          nonZero += out->GetBufferPointer()[i] != 0.0f;
        }
        EXPECT_GT(nonZero, count / 2) << mode; // the comparison is not of zeros
      }
      else
      {
        EXPECT_TRUE(ColorVolumeTest::BitIdentical(baseline.GetPointer(), out.GetPointer()))
          << mode << ", " << M::InstructionSetName(level);
      }
    });
    EXPECT_GE(levels, 1);
    // Negative control: one changed gradient changes the bits.
    const auto copy = ColorVolumeTest::DeepCopy(g.GetPointer());
    copy->GetBufferPointer()[5 * 37 + 9][0] += 17.0f;
    dot->SetInput(copy);
    EXPECT_FALSE(ColorVolumeTest::BitIdentical(baseline.GetPointer(), RunAndDisconnect<DotImage>(dot).GetPointer()))
      << mode;
  }
}

TEST(ColorVolumeKernelLevels, RayCaster)
{
  // Every march of the ray caster on every level: general (oblique, trilinear), shaded with a
  // specular term, the axial (axis-parallel) march with a clip plane, shadows, and a
  // perspective view with the cut-away; anisotropic spacing throughout.
  using namespace RayCastTest;
  const Phantom phantom =
    MakePhantom({ { 29, 27, 25 } }, V(1.0, 1.2, 0.8), [](const itk::Index<3> & i, ColorF & col, float & a) {
      const double r = std::sqrt(std::pow(i[0] - 14.0, 2) + std::pow(i[1] - 13.0, 2) + std::pow(i[2] - 12.0, 2));
      a = float(std::max(0.0, std::min(0.6, (11.0 - r) / 4.0)) * (0.5 + 0.5 * ((i[0] + i[1] + i[2]) % 3 == 0)));
      col = Color(float(i[0]) / 28.0f, float(i[1]) / 26.0f, 0.25f + float(i[2]) / 50.0f);
    });
  struct Case
  {
    const char * name;
    std::function<void(Caster *)> set;
  };
  const Case cases[] = {
    { "general", [](Caster * c) { c->SetViewDirection(V(0.3, 1.0, -0.4)); } },
    { "shaded specular",
      [](Caster * c) {
        c->SetViewDirection(V(-0.6, 0.5, 0.7));
        c->ShadingOn();
        c->SetSpecularCoefficient(0.4);
        c->SetSampleDistance(0.7);
      } },
    { "axial clipped",
      [](Caster * c) {
        c->SetView(View::Anterior);
        c->ShadingOn();
        c->SetSampleDistance(0.25);
        c->AddClipPlane(itk::Point<double, 3>(13.3), c->GetViewDirection());
      } },
    { "shadows",
      [](Caster * c) {
        c->SetView(View::Left);
        c->ShadingOn();
        c->ShadowsOn();
        c->SetLightDirection(V(0.4, -0.5, 0.6));
      } },
    { "perspective cut-away",
      [](Caster * c) {
        c->SetViewDirection(V(0.5, 0.8, 0.3));
        c->SetProjection(Projection::Perspective);
        c->CutAwayOn();
        c->ShadingOn();
        c->SetEarlyRayTerminationThreshold(0.95);
      } },
  };
  for (const Case & k : cases)
  {
    auto caster = MakeCaster(phantom, 41);
    k.set(caster);
    OutImage::Pointer baseline;
    const int levels = ForEachSupportedLevel([&](M::InstructionSet level) {
      const auto out = RunAndDisconnect<OutImage>(caster);
      ASSERT_TRUE(RayCastTest::AllFinite(out.GetPointer())) << k.name;
      if (!baseline)
      {
        baseline = out;
        EXPECT_GT(Center(out)[3], 0.2f) << k.name; // the comparison is not of empty pixels
      }
      else
      {
        EXPECT_TRUE(ColorVolumeTest::BitIdentical(baseline.GetPointer(), out.GetPointer()))
          << k.name << ", " << M::InstructionSetName(level);
      }
    });
    EXPECT_GE(levels, 1);
    // Negative control: a more opaque core changes the bits.
    const auto block = [&](float delta) {
      itk::ImageRegion<3> core({ { 10, 9, 8 } }, { { 9, 9, 9 } });
      itk::ImageRegionIterator<AlphaImage> it(phantom.alpha, core);
      for (; !it.IsAtEnd(); ++it)
      {
        it.Set(it.Get() + delta);
      }
      phantom.alpha->Modified();
    };
    block(0.2f);
    EXPECT_FALSE(ColorVolumeTest::BitIdentical(baseline.GetPointer(), RunAndDisconnect<OutImage>(caster).GetPointer()))
      << k.name;
    block(-0.2f);
  }
}

// The phantom's color kernel on every level, against the voxel-by-voxel definition (VoxelAt, which
// does not go through the dispatched kernel), 8-bit and float.
TEST(ColorVolumeKernelLevels, PhotographicPhantom)
{
  auto phantom = itk::PhotographicPhantomImageSource<>::New();
  phantom->SetSize({ { 203, 150, 2 } });
  using FloatPhantom = itk::PhotographicPhantomImageSource<itk::Image<itk::RGBPixel<float>, 3>>;
  auto floatPhantom = FloatPhantom::New();
  floatPhantom->SetSize({ { 203, 150, 2 } });
  const int levels = ForEachSupportedLevel([&](M::InstructionSet level) {
    const auto rgb = RunAndDisconnect<itk::Image<itk::RGBPixel<unsigned char>, 3>>(phantom.GetPointer());
    const auto rgbFloat = RunAndDisconnect<itk::Image<itk::RGBPixel<float>, 3>>(floatPhantom.GetPointer());
    size_t differ = 0;
    for (itk::IndexValueType y = 0; y < 150; ++y)
    {
      for (itk::IndexValueType x = 0; x < 203; ++x)
      {
        const itk::Index<3> index{ { x, y, 1 } };
        differ += !(rgb->GetPixel(index) == phantom->VoxelAt(index));
        differ += !(rgbFloat->GetPixel(index) == floatPhantom->VoxelAt(index));
      }
    }
    EXPECT_EQ(differ, 0u) << M::InstructionSetName(level);
  });
  EXPECT_GE(levels, 1);
}
