/*=========================================================================
 *
 *  Tests of ColorProfile, RGBToLuvImageFilter and LuvToRGBImageFilter.
 *
 *=========================================================================*/
#include "itkRGBToLuvImageFilter.h"
#include "itkLuvToRGBImageFilter.h"
#include "itkRGBPixel.h"
#include "itkImageRegionIterator.h"

#include "ColorVolumeTestHelpers.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <utility>

namespace
{
using RGB8 = itk::RGBPixel<unsigned char>;
using RGB16 = itk::RGBPixel<unsigned short>;
using RGBF = itk::RGBPixel<float>;
using RGBD = itk::RGBPixel<double>;
using LuvF = itk::Vector<float, 3>;
using LuvD = itk::Vector<double, 3>;

/** An independent long-double reference of the CIE formulas: its own matrix derivation from
 * the primaries (Cramer's rule), its own transfer curves, libm cbrtl. */
struct Reference
{
  long double M[3][3];
  long double white[3];
  int transfer; // 0 sRGB, 1 gamma, 2 linear
  long double gamma;

  Reference(long double xr,
            long double yr,
            long double xg,
            long double yg,
            long double xb,
            long double yb,
            long double xw,
            long double yw,
            int tr,
            long double g)
    : transfer(tr), gamma(g)
  {
    const long double x[3] = { xr, xg, xb }, y[3] = { yr, yg, yb };
    long double P[3][3];
    for (int c = 0; c < 3; ++c)
    {
      P[0][c] = x[c] / y[c];
      P[1][c] = 1.0L;
      P[2][c] = (1.0L - x[c] - y[c]) / y[c];
    }
    white[0] = xw / yw;
    white[1] = 1.0L;
    white[2] = (1.0L - xw - yw) / yw;
    auto det3 = [](long double a[3][3]) {
      return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
             a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    };
    const long double D = det3(P);
    long double S[3];
    for (int c = 0; c < 3; ++c)
    {
      long double Q[3][3];
      for (int r = 0; r < 3; ++r)
      {
        for (int k = 0; k < 3; ++k)
        {
          Q[r][k] = (k == c) ? white[r] : P[r][k];
        }
      }
      S[c] = det3(Q) / D;
    }
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        M[r][c] = P[r][c] * S[c];
      }
    }
  }

  static Reference
  SRGB()
  {
    return Reference(0.64L, 0.33L, 0.30L, 0.60L, 0.15L, 0.06L, 0.3127L, 0.3290L, 0, 2.4L);
  }
  static Reference
  NTSC(int tr, long double g)
  {
    return Reference(0.67L, 0.33L, 0.21L, 0.71L, 0.14L, 0.08L, 0.3101L, 0.3162L, tr, g);
  }

  long double
  Linear(long double c) const
  {
    switch (transfer)
    {
      case 0:
        return c <= 0.04045L ? c / 12.92L : powl((c + 0.055L) / 1.055L, 2.4L);
      case 1:
        return c >= 0 ? powl(c, gamma) : -powl(-c, gamma);
      default:
        return c;
    }
  }

  void
  LuvFromLinear(const long double rgb[3], long double luv[3]) const
  {
    long double X = 0, Y = 0, Z = 0;
    for (int c = 0; c < 3; ++c)
    {
      X += M[0][c] * rgb[c];
      Y += M[1][c] * rgb[c];
      Z += M[2][c] * rgb[c];
    }
    const long double eps = 216.0L / 24389.0L, kappa = 24389.0L / 27.0L;
    const long double t = Y / white[1];
    const long double L = t > eps ? 116.0L * cbrtl(t) - 16.0L : kappa * t;
    const long double d = X + 15 * Y + 3 * Z;
    const long double dn = white[0] + 15 * white[1] + 3 * white[2];
    luv[0] = L;
    if (d == 0)
    {
      luv[1] = luv[2] = 0;
      return;
    }
    luv[1] = 13 * L * (4 * X / d - 4 * white[0] / dn);
    luv[2] = 13 * L * (9 * Y / d - 9 * white[1] / dn);
  }

  void
  Luv(long double r, long double g, long double b, long double luv[3]) const
  {
    const long double rgb[3] = { Linear(r), Linear(g), Linear(b) };
    LuvFromLinear(rgb, luv);
  }
};

template <typename TIn, typename TOut = LuvF>
TOut
Convert(const TIn & in, const itk::ColorProfile & profile = itk::ColorProfile::SRGB())
{
  using InImage = itk::Image<TIn, 2>;
  using OutImage = itk::Image<TOut, 2>;
  auto image = InImage::New();
  image->SetRegions(typename InImage::SizeType{ { 1, 1 } });
  image->Allocate();
  image->FillBuffer(in);
  auto filter = itk::RGBToLuvImageFilter<InImage, OutImage>::New();
  filter->SetInput(image);
  filter->SetProfile(profile);
  filter->Update();
  return filter->GetOutput()->GetPixel({ { 0, 0 } });
}

template <typename T>
bool
AllFinite(const T & v)
{
  return std::isfinite(double(v[0])) && std::isfinite(double(v[1])) && std::isfinite(double(v[2]));
}

double
DeltaE(const LuvF & a, const long double ref[3])
{
  const long double d0 = a[0] - ref[0], d1 = a[1] - ref[1], d2 = a[2] - ref[2];
  return double(sqrtl(d0 * d0 + d1 * d1 + d2 * d2));
}
} // namespace

TEST(ColorProfile, MatrixMapsWhiteToWhite)
{
  for (const itk::ColorProfile & p :
       { itk::ColorProfile::SRGB(), itk::ColorProfile::NTSC1953(), itk::ColorProfile::NTSC1953Linear() })
  {
    EXPECT_TRUE(p.IsValid());
    const auto & m = p.GetRGBToXYZMatrix();
    for (unsigned int r = 0; r < 3; ++r)
    {
      EXPECT_NEAR(m(r, 0) + m(r, 1) + m(r, 2), p.GetWhiteXYZ()[r], 1e-15) << p;
    }
  }
  // D65 and Illuminant C white points from their xy chromaticities.
  EXPECT_NEAR(itk::ColorProfile::SRGB().GetWhiteXYZ()[0], 0.3127 / 0.3290, 1e-15);
  EXPECT_NEAR(itk::ColorProfile::NTSC1953().GetWhiteXYZ()[2], (1 - 0.3101 - 0.3162) / 0.3162, 1e-15);
  // The sRGB matrix's Y row is the familiar (0.2126, 0.7152, 0.0722).
  EXPECT_NEAR(itk::ColorProfile::SRGB().GetRGBToXYZMatrix()(1, 0), 0.2126, 5e-5);
  EXPECT_NEAR(itk::ColorProfile::SRGB().GetRGBToXYZMatrix()(1, 1), 0.7152, 5e-5);
  EXPECT_NEAR(itk::ColorProfile::SRGB().GetRGBToXYZMatrix()(1, 2), 0.0722, 5e-5);
}

TEST(ColorProfile, InvalidProfilesAreReported)
{
  std::string why;
  // Collinear primaries.
  auto p = itk::ColorProfile::FromPrimaries(
    0.3, 0.3, 0.4, 0.4, 0.5, 0.5, 0.33, 0.33, itk::ColorProfileEnums::Transfer::Linear);
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_FALSE(why.empty());
  auto g = itk::ColorProfile::NTSC1953(-1.0);
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_NE(why.find("gamma"), std::string::npos);
}

TEST(ColorProfile, GamutWindowContainsEveryEightBitColor)
{
  // The u*/v* windows used to normalise component opacities must hold every 8-bit color and be
  // tight to within the documented outward rounding (2 units).
  const itk::ColorProfile p = itk::ColorProfile::SRGB();
  double ur[2], vr[2];
  p.ComputeLuvGamutRange(ur, vr);
  const Reference ref = Reference::SRGB();
  long double umin = 0, umax = 0, vmin = 0, vmax = 0;
  for (int r = 0; r < 256; r += 5)
  {
    for (int g = 0; g < 256; g += 5)
    {
      for (int b = 0; b < 256; b += 5)
      {
        long double luv[3];
        ref.Luv(r / 255.0L, g / 255.0L, b / 255.0L, luv);
        umin = std::min(umin, luv[1]);
        umax = std::max(umax, luv[1]);
        vmin = std::min(vmin, luv[2]);
        vmax = std::max(vmax, luv[2]);
      }
    }
  }
  EXPECT_LE(ur[0], double(umin));
  EXPECT_GE(ur[1], double(umax));
  EXPECT_LE(vr[0], double(vmin));
  EXPECT_GE(vr[1], double(vmax));
  EXPECT_GT(ur[0], double(umin) - 2.5);
  EXPECT_LT(ur[1], double(umax) + 2.5);
  EXPECT_GT(vr[0], double(vmin) - 2.5);
  EXPECT_LT(vr[1], double(vmax) + 2.5);
  // Published sRGB extremes: u* of red is 175.0, v* of blue is -130.4, v* of yellow is 107.4.
  EXPECT_NEAR(ur[1], 177.0, 1.0);
  EXPECT_LE(vr[0], -134.0);
}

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

/** A user matrix whose Z row has a large negative blue coefficient: d = X + 15Y + 3Z changes sign
 * among the 8-bit colors, so u' - u'n and v' - v'n saturate near d = 0. */
itk::ColorProfile
UnboundedProfile()
{
  itk::ColorProfile::MatrixType m;
  const double rows[3][3] = { { 0.4124, 0.3576, 0.1805 }, { 0.2126, 0.7152, 0.0722 }, { 0.0193, 0.1192, -2.0 } };
  itk::ColorProfile::XYZType white;
  for (unsigned int r = 0; r < 3; ++r)
  {
    white[r] = 0;
    for (unsigned int c = 0; c < 3; ++c)
    {
      m(r, c) = rows[r][c];
      white[r] += rows[r][c];
    }
  }
  white[2] = 1.089; // the white's Z positive, as D65's
  return itk::ColorProfile::FromMatrix(m, white, itk::ColorProfile::TransferEnum::SRGB, 2.4, "unbounded test matrix");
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

/** ColorVolumeMath::FastCbrt (or FastCbrtUnit) over an array, compiled for the CPU's level as in
 * the filters. */
template <bool Unit>
struct FastCbrtKernel
{
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const float * x, float * y, size_t n)
  {
    for (size_t i = 0; i < n; ++i)
    {
      y[i] = Unit ? itk::ColorVolumeMath::FastCbrtUnit(x[i]) : itk::ColorVolumeMath::FastCbrt(x[i]);
    }
  }
};

/** The worst relative error of FastCbrt<Unit> against the double cube root over every
 * \a stride -th float from \a lo to \a hi (and of the same results one ulp up, the negative
 * control); the baseline's bits against the CPU's level. */
template <bool Unit>
void
CheckFastCbrt(float lo, float hi, uint32_t stride, double bound)
{
  namespace M = itk::ColorVolumeMath;
  uint32_t first, last;
  std::memcpy(&first, &lo, 4);
  std::memcpy(&last, &hi, 4);
  std::vector<float> x;
  x.reserve((last - first) / stride + 2);
  for (uint64_t b = first; b <= last; b += stride)
  {
    const uint32_t bits = static_cast<uint32_t>(b);
    float v;
    std::memcpy(&v, &bits, 4);
    x.push_back(v);
  }
  x.push_back(hi);
  std::vector<float> y(x.size()), base(x.size());
  M::SetInstructionSetLimit(M::InstructionSet::Baseline);
  FastCbrtKernel<Unit>::Run(x.data(), base.data(), x.size());
  M::SetInstructionSetLimit(M::InstructionSet::AVX512);
  M::Dispatch<FastCbrtKernel<Unit>>(x.data(), y.data(), x.size());
  double worst = 0, worstOff = 0;
  for (size_t i = 0; i < x.size(); ++i)
  {
    const double exact = std::cbrt(double(x[i]));
    worst = std::max(worst, std::abs(double(y[i]) / exact - 1.0));
    worstOff = std::max(worstOff, std::abs(double(std::nextafter(y[i], 1e30f)) / exact - 1.0));
  }
  std::cout << (Unit ? "FastCbrtUnit" : "FastCbrt") << ": max relative error " << worst << " over " << x.size()
            << " floats in [" << lo << ", " << hi << "], level " << M::InstructionSetName(M::GetInstructionSet())
            << std::endl;
  EXPECT_LT(worst, bound);
  EXPECT_EQ(0, std::memcmp(base.data(), y.data(), y.size() * sizeof(float)));
  // Negative control: the same results one ulp up break the bound.
  EXPECT_GT(worstOff, bound);
}

TEST(ColorVolumeMath, FastCbrtWithinOneUlpFromEpsilonToFloatMax)
{
  // Every 61st float from CIE epsilon (the smallest argument L* takes) to FLT_MAX, against the
  // double cube root: relative error below 1e-7 (an ulp is 6e-8 to 1.2e-7 of the value), the
  // same bits on every level (the baseline's std::fma is libm's).
  CheckFastCbrt<false>(
    static_cast<float>(itk::ColorVolumeMath::CIEEpsilon), std::numeric_limits<float>::max(), 61, 1e-7);
}

TEST(ColorVolumeMath, FastCbrtUnitWithinOneUlpFromEpsilonToTwo)
{
  // The bounded L*u*v* path's cube root (a table's first guess, one step), over every 7th float
  // of its range [epsilon, 2) (t is at most 1.99 there): the same bound and bits.
  CheckFastCbrt<true>(static_cast<float>(itk::ColorVolumeMath::CIEEpsilon), std::nextafter(2.0f, 0.0f), 7, 1e-7);
  // Below its range (t <= epsilon, where L* does not use it) it stays finite, 0 for 0.
  for (float x : { 0.0f, 1e-38f, 1e-20f, 1e-5f, 0.0078f, -0.5f, -1e-30f })
  {
    EXPECT_TRUE(std::isfinite(itk::ColorVolumeMath::FastCbrtUnit(x))) << x;
  }
  EXPECT_EQ(0.0f, itk::ColorVolumeMath::FastCbrtUnit(0.0f));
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

TEST(RGBToLuvImageFilter, EveryInstructionSetLevelIsBitIdentical)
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
  // Negative control: the comparison sees a one-ulp change.
  levelF = baseF;
  levelF[12345][1] = std::nextafter(levelF[12345][1], 1e9f);
  EXPECT_NE(0, std::memcmp(baseF.data(), levelF.data(), baseF.size() * sizeof(LuvF)));
}

TEST(LuvToRGBImageFilter, AllEightBitColorsRoundTrip)
{
  using InImage = itk::Image<RGB8, 2>;
  using LuvImage = itk::Image<LuvF, 2>;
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
  auto forward = itk::RGBToLuvImageFilter<InImage, LuvImage>::New();
  forward->SetInput(image);
  auto inverse = itk::LuvToRGBImageFilter<LuvImage, InImage>::New();
  inverse->SetInput(forward->GetOutput());
  inverse->Update();
  const RGB8 * out = inverse->GetOutput()->GetBufferPointer();
  unsigned int mismatches = 0;
  for (unsigned int i = 0; i < (1u << 24); ++i)
  {
    if (out[i] != in[i])
    {
      if (++mismatches < 5)
      {
        ADD_FAILURE() << in[i] << " came back as " << out[i];
      }
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(LuvToRGBImageFilter, InverseOfNamedColorsAndProfiles)
{
  for (const itk::ColorProfile & p :
       { itk::ColorProfile::SRGB(), itk::ColorProfile::NTSC1953(), itk::ColorProfile::NTSC1953Linear() })
  {
    const double rgb[3] = { 0.8, 0.25, 0.6 };
    const LuvD luv = Convert<RGBD, LuvD>(RGBD(rgb), p);
    using LI = itk::Image<LuvD, 2>;
    auto image = LI::New();
    image->SetRegions(LI::SizeType{ { 1, 1 } });
    image->Allocate();
    image->FillBuffer(luv);
    auto inv = itk::LuvToRGBImageFilter<LI, itk::Image<RGBD, 2>>::New();
    inv->SetInput(image);
    inv->SetProfile(p);
    inv->Update();
    const RGBD back = inv->GetOutput()->GetPixel({ { 0, 0 } });
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(back[k], rgb[k], 1e-12) << p.GetName();
    }
  }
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

TEST(LuvToRGBImageFilter, ThreadAndStreamInvariance2DAnd3D)
{
  COLORVOL_REQUIRE_DATA(slicePath, "visible-woman/VisibleWomanHeadSlice.png");
  COLORVOL_REQUIRE_DATA(volumePath, "vhf-orbit/VHFColor.mhd");
  {
    using InImage = itk::Image<RGB8, 2>;
    auto luv = itk::RGBToLuvImageFilter<InImage, itk::Image<LuvF, 2>>::New();
    luv->SetInput(ColorVolumeTest::ReadImage<InImage>(slicePath));
    auto inverse = itk::LuvToRGBImageFilter<itk::Image<LuvF, 2>, InImage>::New();
    inverse->SetInput(luv->GetOutput());
    auto back = ColorVolumeTest::ExpectThreadAndStreamInvariance(inverse.GetPointer());
    // The round trip returns the photograph.
    EXPECT_TRUE(
      ColorVolumeTest::BitIdentical(ColorVolumeTest::ReadImage<InImage>(slicePath).GetPointer(), back.GetPointer()));
  }
  {
    using InImage = itk::Image<RGB8, 3>;
    auto luv = itk::RGBToLuvImageFilter<InImage, itk::Image<LuvD, 3>>::New();
    luv->SetInput(ColorVolumeTest::ReadImage<InImage>(volumePath));
    auto inverse = itk::LuvToRGBImageFilter<itk::Image<LuvD, 3>, itk::Image<RGBF, 3>>::New();
    inverse->SetInput(luv->GetOutput());
    ColorVolumeTest::ExpectThreadAndStreamInvariance(inverse.GetPointer(), 4);
    ColorVolumeTest::ExpectProgressReported(inverse.GetPointer());
  }
}

TEST(OutputBufferRecycler, ReusesTheBufferOnlyWhenNobodyElseHoldsIt)
{
  using Image = itk::Image<LuvF, 3>;
  using Recycler = itk::ColorVolumeDetail::OutputBufferRecycler<Image>;
  const Image::RegionType whole(Image::SizeType{ { 32, 16, 8 } });
  auto image = Image::New();
  Recycler recycler;
  image->SetRegions(whole);
  recycler.Allocate(image);
  const Image::PixelContainer * first = image->GetPixelContainer();
  ASSERT_EQ(first, recycler.GetKeptContainer());
  ASSERT_EQ(whole.GetNumberOfPixels(), first->Size());

  // What the pipeline does before each update: the image drops its container; the recycler's
  // reference keeps it alive, so the identity below is not a coincidence of the allocator.
  image->Initialize();
  image->SetRegions(whole);
  recycler.Allocate(image);
  EXPECT_EQ(first, image->GetPixelContainer());

  // A user holding the container (as through DisconnectPipeline) keeps it to themselves.
  Image::PixelContainerPointer held = image->GetPixelContainer();
  image->Initialize();
  image->SetRegions(whole);
  recycler.Allocate(image);
  EXPECT_NE(held.GetPointer(), image->GetPixelContainer());
  EXPECT_EQ(image->GetPixelContainer(), recycler.GetKeptContainer());
  EXPECT_EQ(whole.GetNumberOfPixels(), held->Size());

  // A smaller piece reuses the buffer down to half its capacity, not below.
  const Image::PixelContainer * second = image->GetPixelContainer();
  image->Initialize();
  image->SetRegions(Image::RegionType(Image::SizeType{ { 32, 16, 4 } }));
  recycler.Allocate(image);
  EXPECT_EQ(second, image->GetPixelContainer());
  EXPECT_EQ(whole.GetNumberOfPixels() / 2, image->GetPixelContainer()->Size());
  image->Initialize();
  image->SetRegions(Image::RegionType(Image::SizeType{ { 32, 16, 3 } }));
  recycler.Allocate(image);
  // A new buffer (the old one is freed first, so its container's address may come back).
  EXPECT_EQ(32u * 16u * 3u, image->GetPixelContainer()->Capacity());
  EXPECT_EQ(image->GetPixelContainer(), recycler.GetKeptContainer());
  (void)second;

  // Its buffers start at a 64-byte line, from 2 MiB on at a 2 MiB page (operator new[] gives 16
  // bytes past a line); an import pointer given by the user is left to ImportImageContainer.
  EXPECT_EQ(0u, reinterpret_cast<uintptr_t>(image->GetBufferPointer()) % 64);
  image->Initialize();
  image->SetRegions(Image::RegionType(Image::SizeType{ { 256, 256, 4 } })); // 3 MB
  recycler.Allocate(image);
  EXPECT_EQ(0u, reinterpret_cast<uintptr_t>(image->GetBufferPointer()) % (size_t(1) << 21));
  image->GetPixelContainer()->SetImportPointer(new LuvF[10], 10, true); // freed by delete[]
  EXPECT_EQ(10u, image->GetPixelContainer()->Size());

  // ReleaseDataFlag: the memory must go, so nothing is kept.
  image->ReleaseDataFlagOn();
  image->Initialize();
  image->SetRegions(whole);
  recycler.Allocate(image);
  EXPECT_EQ(nullptr, recycler.GetKeptContainer());
  EXPECT_EQ(whole.GetNumberOfPixels(), image->GetPixelContainer()->Size());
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
