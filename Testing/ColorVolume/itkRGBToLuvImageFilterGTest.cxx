/*=========================================================================
 *
 *  Tests of RGBToLuvImageFilter and its functor: the CIE formulas, the hard cases, accuracy.
 *
 *=========================================================================*/
#include "itkRGBToLuvImageFilter.h"
#include "itkLuvToRGBImageFilter.h"
#include "itkRGBPixel.h"
#include "itkImageRegionIterator.h"

#include "ColorVolumeTestHelpers.h"
#include "LuvTestHelpers.h"

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace LuvTest;

TEST(RGBToLuvImageFilter, WhiteAndBlack)
{
  const LuvF white = Convert(RGB8(static_cast<unsigned char>(255)));
  EXPECT_NEAR(white[0], 100.0, 1e-4);
  EXPECT_NEAR(white[1], 0.0, 1e-4);
  EXPECT_NEAR(white[2], 0.0, 1e-4);
  const LuvD whiteD = Convert<RGB8, LuvD>(RGB8(static_cast<unsigned char>(255)));
  EXPECT_NEAR(whiteD[0], 100.0, 1e-12);
  EXPECT_NEAR(whiteD[1], 0.0, 1e-12);
  EXPECT_NEAR(whiteD[2], 0.0, 1e-12);
  const LuvF black = Convert(RGB8(static_cast<unsigned char>(0)));
  EXPECT_EQ(black[0], 0.0f);
  EXPECT_EQ(black[1], 0.0f);
  EXPECT_EQ(black[2], 0.0f);
  const LuvF blackF = Convert(RGBF(0.0f));
  EXPECT_EQ(blackF[0], 0.0f);
  EXPECT_EQ(blackF[1], 0.0f);
  EXPECT_EQ(blackF[2], 0.0f);
  // 16-bit white, NTSC white (Illuminant C) and linear NTSC white are white as well.
  const LuvF white16 = Convert(RGB16(static_cast<unsigned short>(65535)));
  EXPECT_NEAR(white16[0], 100.0, 1e-4);
  EXPECT_NEAR(white16[1], 0.0, 1e-4);
  const LuvF ntsc = Convert(RGB8(static_cast<unsigned char>(255)), itk::ColorProfile::NTSC1953());
  EXPECT_NEAR(ntsc[0], 100.0, 1e-4);
  EXPECT_NEAR(ntsc[1], 0.0, 1e-4);
  EXPECT_NEAR(ntsc[2], 0.0, 1e-4);
}

TEST(RGBToLuvImageFilter, PrimariesAndSecondaries)
{
  // Published sRGB/D65 values (rounded to 0.01) and the independent long-double reference.
  struct Named
  {
    RGB8 rgb;
    double L, u, v;
  };
  const Named named[] = {
    { RGB8(std::array<unsigned char, 3>{ 255, 0, 0 }.data()), 53.24, 175.01, 37.76 },
    { RGB8(std::array<unsigned char, 3>{ 0, 255, 0 }.data()), 87.73, -83.07, 107.41 },
    { RGB8(std::array<unsigned char, 3>{ 0, 0, 255 }.data()), 32.30, -9.40, -130.34 },
  };
  for (const auto & n : named)
  {
    const LuvF luv = Convert(n.rgb);
    EXPECT_NEAR(luv[0], n.L, 0.02) << n.rgb;
    EXPECT_NEAR(luv[1], n.u, 0.05) << n.rgb;
    EXPECT_NEAR(luv[2], n.v, 0.05) << n.rgb;
  }
  for (const int profileIndex : { 0, 1, 2 })
  {
    const itk::ColorProfile profile = profileIndex == 0   ? itk::ColorProfile::SRGB()
                                      : profileIndex == 1 ? itk::ColorProfile::NTSC1953()
                                                          : itk::ColorProfile::NTSC1953Linear();
    const Reference ref = profileIndex == 0   ? Reference::SRGB()
                          : profileIndex == 1 ? Reference::NTSC(1, 2.2L)
                                              : Reference::NTSC(2, 1.0L);
    for (int code = 1; code < 8; ++code)
    {
      const unsigned char c[3] = { static_cast<unsigned char>((code & 1) ? 255 : 0),
                                   static_cast<unsigned char>((code & 2) ? 255 : 0),
                                   static_cast<unsigned char>((code & 4) ? 255 : 0) };
      long double expected[3];
      ref.Luv(c[0] / 255.0L, c[1] / 255.0L, c[2] / 255.0L, expected);
      const LuvD d = Convert<RGB8, LuvD>(RGB8(c), profile);
      const LuvF f = Convert<RGB8, LuvF>(RGB8(c), profile);
      for (int k = 0; k < 3; ++k)
      {
        EXPECT_NEAR(d[k], double(expected[k]), 1e-9) << profile.GetName() << " " << RGB8(c);
        EXPECT_NEAR(f[k], double(expected[k]), 1e-4) << profile.GetName() << " " << RGB8(c);
      }
    }
  }
}

TEST(RGBToLuvImageFilter, LightnessContinuousAtEpsilon)
{
  // Linear input makes Y/Yn = the gray level exactly, so the threshold can be straddled.
  const itk::ColorProfile linear = itk::ColorProfile::NTSC1953Linear();
  const double eps = 216.0 / 24389.0;
  double previous = -1.0;
  for (const double t : { eps * (1 - 1e-6), eps * (1 - 1e-12), eps, eps * (1 + 1e-12), eps * (1 + 1e-6) })
  {
    const LuvD luv = Convert<RGBD, LuvD>(RGBD(t), linear);
    EXPECT_NEAR(luv[0], 8.0, 1e-4) << t;
    EXPECT_NEAR(luv[0], 24389.0 / 27.0 * t, 1e-8) << "slope kappa on both sides, t = " << t;
    EXPECT_GT(luv[0], previous);
    previous = luv[0];
    const LuvF lf = Convert<RGBF, LuvF>(RGBF(static_cast<float>(t)), linear);
    EXPECT_NEAR(lf[0], 8.0, 1e-4);
  }
  // Exactly at epsilon both branches give 8.
  const LuvD at = Convert<RGBD, LuvD>(RGBD(eps), linear);
  EXPECT_NEAR(at[0], 8.0, 1e-12);
}

TEST(RGBToLuvImageFilter, OutOfRangeFloatInputIsNotClamped)
{
  const Reference ref = Reference::SRGB();
  const double cases[][3] = { { -0.1, 0.5, 1.2 }, { 1.5, 1.5, 1.5 }, { -0.02, -0.02, -0.02 }, { 2.0, -0.3, 0.7 } };
  for (const auto & c : cases)
  {
    long double expected[3];
    ref.Luv(c[0], c[1], c[2], expected);
    const RGBD in(c);
    const LuvD out = Convert<RGBD, LuvD>(in);
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(out[k], double(expected[k]), 1e-9 * std::max(1.0, std::abs(double(expected[k])))) << in;
    }
  }
  // Above 1 the power segment continues: L*(1.5 gray) > 100; below 0 the linear segment: L* < 0.
  EXPECT_GT(Convert(RGBF(1.5f))[0], 100.0f);
  const LuvF neg = Convert(RGBF(-0.02f));
  EXPECT_NEAR(neg[0], 24389.0 / 27.0 * (-0.02 / 12.92), 1e-4);
  // Gamma profiles use the odd extension: L* of -c is -L*(c) on the linear branch.
  const LuvD g = Convert<RGBD, LuvD>(RGBD(-0.05), itk::ColorProfile::NTSC1953());
  EXPECT_NEAR(g[0], -24389.0 / 27.0 * std::pow(0.05, 2.2), 1e-9);
}

TEST(RGBToLuvImageFilter, DenormalAndExtremeInputStayFinite)
{
  const float fmin = std::numeric_limits<float>::denorm_min();
  const float fmax = std::numeric_limits<float>::max();
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float values[] = { 0.0f, -0.0f, fmin, -fmin, 1e-40f, 1e-30f, 1e30f, -1e30f, fmax, -fmax, inf, -inf, nan };
  const size_t n = sizeof(values) / sizeof(values[0]);
  for (const itk::ColorProfile & p :
       { itk::ColorProfile::SRGB(), itk::ColorProfile::NTSC1953(), itk::ColorProfile::NTSC1953Linear() })
  {
    for (size_t i = 0; i < n; ++i)
    {
      for (size_t j = 0; j < n; ++j)
      {
        for (size_t k = 0; k < n; k += 2)
        {
          const float v[3] = { values[i], values[j], values[k] };
          const LuvF f = Convert<RGBF, LuvF>(RGBF(v), p);
          ASSERT_TRUE(AllFinite(f)) << p.GetName() << " " << RGBF(v) << " -> " << f;
          const double dv[3] = { v[0], v[1], v[2] };
          const LuvD d = Convert<RGBD, LuvD>(RGBD(dv), p);
          ASSERT_TRUE(AllFinite(d)) << p.GetName() << " " << RGBD(dv) << " -> " << d;
        }
      }
    }
  }
  // Double input beyond float's range as well.
  const double huge[3] = { 1e300, -1e300, std::numeric_limits<double>::max() };
  EXPECT_TRUE(AllFinite(Convert<RGBD, LuvF>(RGBD(huge))));
  EXPECT_TRUE(AllFinite(Convert<RGBD, LuvD>(RGBD(huge))));
  // Denormal gray: L* = kappa * Y, u* = v* = 0 to rounding, and never NaN.
  const LuvD dg = Convert<RGBD, LuvD>(RGBD(1e-310));
  EXPECT_NEAR(dg[0], 24389.0 / 27.0 * 1e-310 / 12.92, 1e-318);
  EXPECT_NEAR(dg[1], 0.0, 1e-300);
  const LuvF fg = Convert<RGBF, LuvF>(RGBF(1e-40f));
  EXPECT_TRUE(AllFinite(fg));
  EXPECT_GE(fg[0], 0.0f);
  EXPECT_LT(fg[0], 1e-35f);
}

TEST(RGBToLuvImageFilter, ZeroChromaticityDenominator)
{
  // Out-of-gamut linear RGB with X + 15Y + 3Z = 0 but Y != 0: u* = v* = 0, L* from Y.
  const itk::ColorProfile p = itk::ColorProfile::NTSC1953Linear();
  const auto & m = p.GetRGBToXYZMatrix();
  double d[3];
  for (int c = 0; c < 3; ++c)
  {
    d[c] = m(0, c) + 15 * m(1, c) + 3 * m(2, c);
  }
  // Choose r = 1, g = 0 and b so that d == 0 exactly in double arithmetic if possible.
  const double rgb[3] = { 1.0, 0.0, -d[0] / d[2] };
  const LuvD out = Convert<RGBD, LuvD>(RGBD(rgb), p);
  EXPECT_TRUE(AllFinite(out));
  const double Y = m(1, 0) * rgb[0] + m(1, 2) * rgb[2];
  const double expectedL = Y > 216.0 / 24389.0 ? 116 * std::cbrt(Y) - 16 : 24389.0 / 27.0 * Y;
  EXPECT_NEAR(out[0], expectedL, 1e-9);
  EXPECT_LE(std::abs(out[1]), 13 * std::abs(expectedL) * 1e4 + 1e-9); // saturated, finite
}

TEST(RGBToLuvImageFilter, InputPixelTypesAgree)
{
  // RGBPixel and Vector input, 8-bit, 16-bit and float give the same L*u*v* for the same color.
  const unsigned char c8[3] = { 200, 120, 40 };
  const LuvD a = Convert<RGB8, LuvD>(RGB8(c8));
  const LuvD b = Convert<itk::Vector<unsigned char, 3>, LuvD>(itk::Vector<unsigned char, 3>(c8));
  const unsigned short c16[3] = { 200 * 257, 120 * 257, 40 * 257 };
  const LuvD c = Convert<RGB16, LuvD>(RGB16(c16));
  const double cf[3] = { 200 / 255.0, 120 / 255.0, 40 / 255.0 };
  const LuvD d = Convert<RGBD, LuvD>(RGBD(cf));
  const float cff[3] = { 200 / 255.0f, 120 / 255.0f, 40 / 255.0f };
  const LuvD e = Convert<itk::Vector<float, 3>, LuvD>(itk::Vector<float, 3>(cff));
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_EQ(a[k], b[k]);
    EXPECT_NEAR(a[k], c[k], 1e-12);
    EXPECT_NEAR(a[k], d[k], 1e-12);
    EXPECT_NEAR(a[k], e[k], 1e-5);
  }
  // A user matrix equal to sRGB's gives sRGB's result.
  const itk::ColorProfile s = itk::ColorProfile::SRGB();
  const itk::ColorProfile user =
    itk::ColorProfile::FromMatrix(s.GetRGBToXYZMatrix(), s.GetWhiteXYZ(), itk::ColorProfileEnums::Transfer::SRGB);
  const LuvD u = Convert<RGB8, LuvD>(RGB8(c8), user);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_EQ(a[k], u[k]);
  }
  // A user white point scaled by 100 (Yn = 100 convention) changes nothing: L* uses Y/Yn.
  auto m100 = s.GetRGBToXYZMatrix();
  m100 *= 100.0;
  const itk::ColorProfile scaled =
    itk::ColorProfile::FromMatrix(m100, s.GetWhiteXYZ() * 100.0, itk::ColorProfileEnums::Transfer::SRGB);
  const LuvD sc = Convert<RGB8, LuvD>(RGB8(c8), scaled);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(a[k], sc[k], 1e-11);
  }
}

TEST(RGBToLuvImageFilter, EverySixteenBitGrayAndRamp)
{
  // 16-bit input through its 65536-entry table against the reference.
  using InImage = itk::Image<RGB16, 2>;
  using OutImage = itk::Image<LuvD, 2>;
  auto image = InImage::New();
  image->SetRegions(InImage::SizeType{ { 256, 256 } });
  image->Allocate();
  unsigned short * p = &image->GetBufferPointer()[0][0];
  for (unsigned int i = 0; i < 65536; ++i)
  {
    p[3 * i] = static_cast<unsigned short>(i);
    p[3 * i + 1] = static_cast<unsigned short>(65535 - i);
    p[3 * i + 2] = static_cast<unsigned short>((i * 7919u) & 0xffff);
  }
  auto filter = itk::RGBToLuvImageFilter<InImage, OutImage>::New();
  filter->SetInput(image);
  filter->Update();
  const Reference ref = Reference::SRGB();
  double worst = 0;
  const LuvD * o = filter->GetOutput()->GetBufferPointer();
  for (unsigned int i = 0; i < 65536; ++i)
  {
    long double e[3];
    ref.Luv(p[3 * i] / 65535.0L, p[3 * i + 1] / 65535.0L, p[3 * i + 2] / 65535.0L, e);
    for (int k = 0; k < 3; ++k)
    {
      worst = std::max(worst, std::abs(double(o[i][k] - e[k])));
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(RGBToLuvImageFilter, BoundedFormulasOnlyWhereTheyHold)
{
  // The bounded formulas (and the AVX-512 kernels) for integer input under the built-in
  // profiles; the general path, with saturation, for float input and for a matrix that lets
  // d = X + 15Y + 3Z vanish for colors other than black.
  EXPECT_TRUE((itk::Functor::RGBToLuv<RGB8, LuvF>().IsBounded()));
  EXPECT_TRUE((itk::Functor::RGBToLuv<RGB16, LuvD>().IsBounded()));
  EXPECT_FALSE((itk::Functor::RGBToLuv<RGBF, LuvF>().IsBounded()));
  for (const itk::ColorProfile & p : { itk::ColorProfile::NTSC1953(), itk::ColorProfile::NTSC1953Linear() })
  {
    itk::Functor::RGBToLuv<RGB8, LuvF> f;
    f.SetProfile(p);
    EXPECT_TRUE(f.IsBounded()) << p.GetName();
  }
  itk::Functor::RGBToLuv<RGB8, LuvF> f;
  f.SetProfile(UnboundedProfile());
  ASSERT_TRUE(f.GetProfile().IsValid());
  EXPECT_FALSE(f.IsBounded());
  // Every 8-bit color: finite, and some saturate (|u'-u'n| or |v'-v'n| = 1e4, so that
  // |u*| or |v*| is 13e4 L*): the saturation is live on this path.
  std::vector<RGB8> in(1u << 24);
  for (unsigned int i = 0; i < (1u << 24); ++i)
  {
    in[i][0] = static_cast<unsigned char>(i & 255);
    in[i][1] = static_cast<unsigned char>((i >> 8) & 255);
    in[i][2] = static_cast<unsigned char>(i >> 16);
  }
  std::vector<LuvF> out(in.size());
  f.Convert(in.data(), out.data(), in.size());
  size_t saturated = 0, nonFinite = 0;
  for (const LuvF & o : out)
  {
    nonFinite += AllFinite(o) ? 0 : 1;
    const float limit = 13e4f * std::abs(o[0]) * (1.0f - 1e-6f);
    saturated += (o[0] != 0.0f && (std::abs(o[1]) >= limit || std::abs(o[2]) >= limit)) ? 1 : 0;
  }
  EXPECT_EQ(nonFinite, 0u);
  EXPECT_GT(saturated, 0u);
  std::cout << saturated << " of 2^24 colors saturate under the unbounded matrix" << std::endl;
}

TEST(RGBToLuvImageFilter, AllEightBitColorsAccuracy)
{
  // Every one of the 2^24 8-bit colors: float output within dE*uv 2e-4, double within 1e-9 of the
  // long-double reference. The reference is tabulated per channel (the transfer curve), then the
  // formulas are evaluated for every color.
  using InImage = itk::Image<RGB8, 2>;
  auto image = InImage::New();
  image->SetRegions(InImage::SizeType{ { 4096, 4096 } });
  image->Allocate();
  RGB8 * in = image->GetBufferPointer();
  for (unsigned int i = 0; i < (1u << 24); ++i)
  {
    in[i][0] = static_cast<unsigned char>(i & 255);
    in[i][1] = static_cast<unsigned char>((i >> 8) & 255);
    in[i][2] = static_cast<unsigned char>(i >> 16);
  }
  auto ff = itk::RGBToLuvImageFilter<InImage, itk::Image<LuvF, 2>>::New();
  ff->SetInput(image);
  ff->Update();
  auto fd = itk::RGBToLuvImageFilter<InImage, itk::Image<LuvD, 2>>::New();
  fd->SetInput(image);
  fd->Update();
  // The baseline level too: on AVX-512 the float path's cube root differs (FastCbrtUnit).
  namespace M = itk::ColorVolumeMath;
  auto fb = itk::RGBToLuvImageFilter<InImage, itk::Image<LuvF, 2>>::New();
  fb->SetInput(image);
  M::SetInstructionSetLimit(M::InstructionSet::Baseline);
  fb->Update();
  M::SetInstructionSetLimit(M::InstructionSet::AVX512);
  const LuvF * ob = fb->GetOutput()->GetBufferPointer();
  const LuvF * of = ff->GetOutput()->GetBufferPointer();
  const LuvD * od = fd->GetOutput()->GetBufferPointer();

  const Reference ref = Reference::SRGB();
  long double lin[256];
  for (int c = 0; c < 256; ++c)
  {
    lin[c] = ref.Linear(c / 255.0L);
  }
  double worstF = 0, worstD = 0, worstB = 0;
  unsigned int worstFIndex = 0;
  for (unsigned int i = 0; i < (1u << 24); ++i)
  {
    const long double rgb[3] = { lin[i & 255], lin[(i >> 8) & 255], lin[i >> 16] };
    long double e[3];
    ref.LuvFromLinear(rgb, e);
    const double dEf = DeltaE(of[i], e);
    worstB = std::max(worstB, DeltaE(ob[i], e));
    if (dEf > worstF)
    {
      worstF = dEf;
      worstFIndex = i;
    }
    for (int k = 0; k < 3; ++k)
    {
      worstD = std::max(worstD, double(fabsl(od[i][k] - e[k])));
    }
  }
  RecordProperty("MaxDeltaEFloat", std::to_string(worstF));
  RecordProperty("MaxErrorDouble", std::to_string(worstD));
  std::cout << "max dE*uv float = " << worstF << " (at " << in[worstFIndex] << "; on the baseline level " << worstB
            << "), max |error| double = " << worstD << std::endl;
  EXPECT_LE(worstF, 2e-4);
  EXPECT_LE(worstB, 2e-4);
  EXPECT_LE(worstD, 1e-9);
}

TEST(RGBToLuvImageFilter, ObjectBasics)
{
  using FilterType = itk::RGBToLuvImageFilter<itk::Image<RGB8, 3>, itk::Image<LuvF, 3>>;
  auto filter = FilterType::New();
  EXPECT_STREQ(filter->GetNameOfClass(), "RGBToLuvImageFilter");
  EXPECT_EQ(filter->GetProfile(), itk::ColorProfile::SRGB());
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetProfile(itk::ColorProfile::NTSC1953()));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetProfileToNTSC1953Linear());
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetProfileToSRGB());
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetProfileToNTSC1953(2.4));
  std::ostringstream os;
  filter->Print(os);
  EXPECT_NE(os.str().find("Profile: NTSC 1953"), std::string::npos) << os.str();
  EXPECT_NE(os.str().find("Gamma 2.4"), std::string::npos) << os.str();

  auto inverse = itk::LuvToRGBImageFilter<itk::Image<LuvF, 3>, itk::Image<RGB8, 3>>::New();
  EXPECT_STREQ(inverse->GetNameOfClass(), "LuvToRGBImageFilter");
  COLORVOL_EXPECT_MTIME_BUMP(inverse, SetProfile(itk::ColorProfile::NTSC1953()));
}

TEST(RGBToLuvImageFilter, InvalidProfileThrowsAtUpdate)
{
  using InImage = itk::Image<RGB8, 2>;
  auto image = InImage::New();
  image->SetRegions(InImage::SizeType{ { 2, 2 } });
  image->Allocate();
  image->FillBuffer(RGB8(static_cast<unsigned char>(10)));
  auto filter = itk::RGBToLuvImageFilter<InImage, itk::Image<LuvF, 2>>::New();
  filter->SetInput(image);
  filter->SetProfile(itk::ColorProfile::NTSC1953(0.0)); // accepted by the setter...
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "RGBToLuvImageFilter", "Profile", "gamma", "0.0");
  auto inverse = itk::LuvToRGBImageFilter<itk::Image<LuvF, 2>, InImage>::New();
  inverse->SetInput(filter->GetOutput());
  inverse->SetProfile(itk::ColorProfile::FromPrimaries(
    0.3, 0.3, 0.4, 0.4, 0.5, 0.5, 0.33, 0.33, itk::ColorProfileEnums::Transfer::Linear));
  filter->SetProfileToSRGB();
  COLORVOL_EXPECT_ITK_EXCEPTION(inverse->Update(), "LuvToRGBImageFilter", "Profile", "matrix");
}

TEST(RGBToLuvImageFilter, ThreadAndStreamInvariance2D)
{
  using InImage = itk::Image<RGB8, 2>;
  COLORVOL_REQUIRE_DATA(path, "visible-woman/VisibleWomanHeadSlice.png");
  auto image = ColorVolumeTest::ReadImage<InImage>(path);
  auto source = ColorVolumeTest::MakeStreamingSource(image.GetPointer());
  auto filter = itk::RGBToLuvImageFilter<InImage, itk::Image<LuvF, 2>>::New();
  filter->SetInput(source->GetOutput());
  auto out = ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer());
  // Same values as the per-pixel functor.
  const auto & functor = filter->GetFunctor();
  itk::ImageRegionConstIterator<InImage> it(image, image->GetBufferedRegion());
  const LuvF * o = out->GetBufferPointer();
  for (size_t i = 0; !it.IsAtEnd(); ++it, ++i)
  {
    ASSERT_EQ(functor(it.Get()), o[i]);
  }
}

TEST(RGBToLuvImageFilter, RequestedRegionNarrowerThanTheInputGivesTheSameValues)
{
  // The filter converts lines that follow each other in memory as one run; here the requested
  // region is narrower than the input's buffer, so every input line starts a new run (and the
  // 64-pixel kernel steps and the portable loop's rest fall elsewhere on each line).
  using InImage = itk::Image<RGB8, 3>;
  using OutImage = itk::Image<LuvF, 3>;
  auto image = InImage::New();
  image->SetRegions(InImage::SizeType{ { 141, 9, 5 } });
  image->Allocate();
  std::mt19937 rng(11);
  for (RGB8 *p = image->GetBufferPointer(), *end = p + image->GetBufferedRegion().GetNumberOfPixels(); p != end; ++p)
  {
    p->Set(static_cast<unsigned char>(rng()), static_cast<unsigned char>(rng()), static_cast<unsigned char>(rng()));
  }
  auto whole = itk::RGBToLuvImageFilter<InImage, OutImage>::New();
  whole->SetInput(image);
  whole->Update();
  auto part = itk::RGBToLuvImageFilter<InImage, OutImage>::New();
  part->SetInput(image);
  part->SetNumberOfWorkUnits(1);
  const OutImage::RegionType box(OutImage::IndexType{ { 5, 1, 0 } }, OutImage::SizeType{ { 130, 7, 5 } });
  part->GetOutput()->SetRequestedRegion(box);
  part->Update();
  ASSERT_EQ(part->GetOutput()->GetBufferedRegion(), box);
  itk::ImageRegionConstIterator<OutImage> a(whole->GetOutput(), box), b(part->GetOutput(), box);
  size_t compared = 0;
  for (; !a.IsAtEnd(); ++a, ++b, ++compared)
  {
    ASSERT_EQ(a.Get(), b.Get()) << a.GetIndex();
  }
  EXPECT_EQ(compared, box.GetNumberOfPixels());
  // Negative control: the same comparison shifted by one voxel fails.
  OutImage::RegionType shifted = box;
  shifted.SetIndex(0, 4);
  itk::ImageRegionConstIterator<OutImage> c(whole->GetOutput(), shifted);
  bool differs = false;
  for (b.GoToBegin(); !c.IsAtEnd(); ++c, ++b)
  {
    differs = differs || c.Get() != b.Get();
  }
  EXPECT_TRUE(differs);
}

TEST(RGBToLuvImageFilter, ThreadAndStreamInvariance3D)
{
  using InImage = itk::Image<RGB8, 3>;
  COLORVOL_REQUIRE_DATA(path, "vhf-orbit/VHFColor.mhd");
  auto image = ColorVolumeTest::ReadImage<InImage>(path);
  auto source = ColorVolumeTest::MakeStreamingSource(image.GetPointer());
  auto filter = itk::RGBToLuvImageFilter<InImage, itk::Image<LuvD, 3>>::New();
  filter->SetInput(source->GetOutput());
  filter->SetProfileToNTSC1953();
  ColorVolumeTest::ExpectThreadAndStreamInvariance(filter.GetPointer());
  ColorVolumeTest::ExpectProgressReported(filter.GetPointer());
}

TEST(RGBToLuvImageFilter, ReExecutionGivesFreshValuesAndLeavesAKeptOutputAlone)
{
  using InImage = itk::Image<RGB8, 3>;
  using OutImage = itk::Image<LuvF, 3>;
  std::mt19937 rng(11);
  auto input = ColorVolumeTest::MakeImage<RGB8, 3>(itk::Size<3>{ { 40, 30, 6 } }, [&rng](const itk::Index<3> &) {
    RGB8 p;
    p.Set(static_cast<unsigned char>(rng()), static_cast<unsigned char>(rng()), static_cast<unsigned char>(rng()));
    return p;
  });
  const auto fresh = [&input](bool ntsc) {
    auto f = itk::RGBToLuvImageFilter<InImage, OutImage>::New();
    f->SetInput(input);
    if (ntsc)
    {
      f->SetProfileToNTSC1953();
    }
    f->Update();
    return OutImage::Pointer(f->GetOutput());
  };
  const auto srgb = fresh(false);
  const auto ntsc = fresh(true);
  ASSERT_FALSE(ColorVolumeTest::BitIdentical(srgb.GetPointer(), ntsc.GetPointer())); // negative control

  auto filter = itk::RGBToLuvImageFilter<InImage, OutImage>::New();
  filter->SetInput(input);
  filter->Update();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(srgb.GetPointer(), filter->GetOutput()));
  filter->SetProfileToNTSC1953(); // re-executes into the recycled buffer
  filter->Update();
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(ntsc.GetPointer(), filter->GetOutput()));

  // The user keeps the output; the next update must not write into it.
  OutImage::Pointer kept = filter->GetOutput();
  kept->DisconnectPipeline();
  filter->SetProfileToSRGB();
  filter->Update();
  EXPECT_NE(kept->GetBufferPointer(), filter->GetOutput()->GetBufferPointer());
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(srgb.GetPointer(), filter->GetOutput()));
  EXPECT_TRUE(ColorVolumeTest::BitIdentical(ntsc.GetPointer(), kept.GetPointer()));
}

TEST(RGBToLuvImageFilter, FloatInputCurveTableAndFallbackAgreeAcrossLevels)
{
  // Float RGB to float L*u*v* takes the transfer curve's power from a table where it covers the
  // value (2^-5 to 8) and from FastPow elsewhere (HDR above 8; a gamma curve's values below
  // 2^-5; gamma 5, beyond the table). Every level and the one-pixel operator give the same bits,
  // and the values are the double path's to float accuracy (as the benchmark's dE*uv, 5.5e-5).
  namespace M = itk::ColorVolumeMath;
  std::mt19937 random(20261218);
  std::uniform_real_distribution<float> unit(-0.1f, 1.1f), hdr(-20.0f, 40.0f), dark(0.0f, 0.04f);
  std::vector<RGBF> in(4099);
  for (size_t i = 0; i < in.size(); ++i)
  {
    auto & dist = (i % 5 == 3) ? hdr : ((i % 5 == 4) ? dark : unit);
    in[i] = RGBF(std::array<float, 3>{ dist(random), dist(random), dist(random) }.data());
  }
  in[7] = RGBF(std::array<float, 3>{ 8.0f, 7.999999f, 0x1p-5f }.data());
  in[11] = RGBF(std::array<float, 3>{ 1.0f, 0.04045f, std::nextafter(0.04045f, 1.0f) }.data());
  for (const itk::ColorProfile & profile :
       { itk::ColorProfile::SRGB(), itk::ColorProfile::NTSC1953(), itk::ColorProfile::NTSC1953(5.0) })
  {
    itk::Functor::RGBToLuv<RGBF, LuvF> functor;
    functor.SetProfile(profile);
    itk::Functor::RGBToLuv<RGBD, LuvD> reference;
    reference.SetProfile(profile);
    std::vector<LuvF> best(in.size());
    functor.Convert(in.data(), best.data(), in.size());
    for (auto level : { M::InstructionSet::Baseline, M::InstructionSet::AVX2, M::InstructionSet::AVX512 })
    {
      M::SetInstructionSetLimit(level);
      std::vector<LuvF> out(in.size());
      functor.Convert(in.data(), out.data(), in.size());
      EXPECT_EQ(0, std::memcmp(out.data(), best.data(), out.size() * sizeof(LuvF)))
        << profile.GetName() << " at level " << M::InstructionSetName(level);
    }
    M::SetInstructionSetLimit(M::InstructionSet::AVX512);
    double worstDeltaE = 0.0, worstL = 0.0;
    for (size_t i = 0; i < in.size(); ++i)
    {
      const LuvF one = functor(in[i]);
      ASSERT_EQ(0, std::memcmp(&one, &best[i], sizeof(LuvF))) << profile.GetName() << " " << in[i];
      const double d[3] = { in[i][0], in[i][1], in[i][2] };
      const LuvD exact = reference(RGBD(d));
      // L* for colors without negative components (Y then has no cancellation), HDR included;
      // dE*uv for in-gamut colors (out of gamut, float's u* v* lose digits to cancellations in
      // d and Y on any path).
      const bool positive = std::min({ d[0], d[1], d[2] }) >= 0.0;
      if (positive)
      {
        worstL = std::max(worstL, std::abs(double(best[i][0]) - exact[0]) / std::max(1.0, std::abs(exact[0])));
      }
      const bool inGamut = positive && std::max({ d[0], d[1], d[2] }) <= 1.0;
      if (inGamut)
      {
        double sum = 0.0;
        for (int k = 0; k < 3; ++k)
        {
          sum += (double(best[i][k]) - exact[k]) * (double(best[i][k]) - exact[k]);
        }
        worstDeltaE = std::max(worstDeltaE, std::sqrt(sum));
      }
    }
    std::cout << profile.GetName() << ": max dE*uv in gamut " << worstDeltaE << ", L* relative " << worstL << std::endl;
    EXPECT_LT(worstDeltaE, 1e-4) << profile.GetName();
    EXPECT_LT(worstL, 5e-7) << profile.GetName();
  }
}
