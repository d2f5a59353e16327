/*=========================================================================
 *
 *  Tests of the fast cube roots and powers (itkColorVolumeFastMath.h, itkColorVolumePowerCurve.h):
 *  cube roots under one ulp over their ranges, the power within 1e-13, the curve table within one
 *  ulp.
 *
 *=========================================================================*/
#include "itkColorVolumeMath.h"
#include "itkColorVolumePowerCurve.h"
#include "itkPhotographicPhantomKernels.h"
#include "itkLuvToRGBImageFilter.h"
#include "itkRGBToLuvImageFilter.h"

#include "ColorVolumeTestHelpers.h"
#include "LuvTestHelpers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace LuvTest;

namespace
{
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
} // namespace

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

namespace
{
/** ColorVolumeMath::FastPow over arrays, compiled for the CPU's level as in the filters. */
struct FastPowKernel
{
  static ITK_COLORVOLUME_ALWAYS_INLINE void
  Run(const double * x, const double * e, double * y, size_t n)
  {
    for (size_t i = 0; i < n; ++i)
    {
      y[i] = itk::ColorVolumeMath::FastPow(x[i], e[i]);
    }
  }
};
} // namespace

TEST(ColorVolumeMath, FastPowWithin1e13OfThePowerAndAsFloatThePowersFloat)
{
  namespace M = itk::ColorVolumeMath;
  // Bases over 2^-1074 (subnormal) ... 2^20 and exponents 0.05 ... 12, every power a float can
  // hold (|e log2 x| <= 150), against std::pow in long double.
  std::mt19937_64 random(20261217);
  std::uniform_real_distribution<double> mantissa(1.0, 2.0), exponent(0.05, 12.0);
  std::vector<double> x, e;
  while (x.size() < 2000000)
  {
    const double base = std::ldexp(mantissa(random), int(random() % 1095) - 1075);
    const double power = exponent(random);
    if (std::abs(power * std::log2(base)) <= 150.0)
    {
      x.push_back(base);
      e.push_back(power);
    }
  }
  for (double special : { 1.0, 0.5, 2.0, std::nextafter(1.0, 0.0), std::nextafter(1.0, 2.0), 1.0 / 3.0 })
  {
    x.push_back(special);
    e.push_back(1.5);
  }
  std::vector<double> y(x.size()), base(x.size());
  M::SetInstructionSetLimit(M::InstructionSet::Baseline);
  FastPowKernel::Run(x.data(), e.data(), base.data(), x.size());
  M::SetInstructionSetLimit(M::InstructionSet::AVX512);
  M::Dispatch<FastPowKernel>(x.data(), e.data(), y.data(), x.size());
  EXPECT_EQ(0, std::memcmp(base.data(), y.data(), y.size() * sizeof(double))) << "levels differ";
  double worst = 0.0, worstOff = 0.0;
  size_t floatDiffers = 0;
  for (size_t i = 0; i < x.size(); ++i)
  {
    const long double exact = std::pow(static_cast<long double>(x[i]), static_cast<long double>(e[i]));
    worst = std::max(worst, double(std::abs(y[i] / exact - 1.0L)));
    // Negative control: the power of an exponent 1e-12 off.
    const double off = M::FastPow(x[i], e[i] * (1.0 + 1e-12));
    worstOff = std::max(worstOff, double(std::abs(off / exact - 1.0L)));
    const float asFloat = static_cast<float>(y[i]), nearest = static_cast<float>(exact);
    if (asFloat != nearest)
    {
      ++floatDiffers;
      EXPECT_EQ(std::nextafter(asFloat, nearest), nearest) << x[i] << "^" << e[i] << ": more than one float off";
    }
  }
  std::cout << "FastPow: max relative error " << worst << " over " << x.size() << " powers; as float " << floatDiffers
            << " differ from the nearest float, level " << M::InstructionSetName(M::GetInstructionSet()) << std::endl;
  EXPECT_LT(worst, 1e-13);
  EXPECT_GT(worstOff, 1e-13);
  EXPECT_LE(floatDiffers, x.size() / 100000);
  // Exact where the power is: 1^e, 2^n, (1/2)^n.
  EXPECT_EQ(1.0, M::FastPow(1.0, 2.4));
  EXPECT_EQ(8.0, M::FastPow(2.0, 3.0));
  EXPECT_EQ(0.0625, M::FastPow(0.5, 4.0));
  EXPECT_EQ(0x1p-1000, M::FastExp2(-1000.0));
  // Subnormal bases.
  EXPECT_NEAR(M::FastPow(0x1p-1074, 0.1) / std::pow(0x1p-1074, 0.1), 1.0, 1e-13);
  EXPECT_NEAR(M::FastPow(3e-310, 0.05) / std::pow(3e-310, 0.05), 1.0, 1e-13);
  // Saturation: a power below 2^-1022 is 2^-1022 (0 as a float), above 2^1023 it is 2^1023.
  EXPECT_EQ(0x1p-1022, M::FastPow(1e-300, 5.0));
  EXPECT_EQ(0.0f, static_cast<float>(M::FastPow(1e-300, 5.0)));
  EXPECT_EQ(0x1p1023, M::FastPow(1e300, 5.0));
}

namespace
{
/** The largest error of \a table over the floats of [Lower, Upper), every \a stride-th, in ulps of
 * the float nearest to the double power, and the fraction of values that are that float. */
std::pair<double, double>
PowerCurveError(const itk::ColorVolumeMath::PowerCurveTable & table, double gamma, double offset, uint32_t stride)
{
  using Table = itk::ColorVolumeMath::PowerCurveTable;
  uint32_t bits, end;
  const float lower = Table::Lower, upper = Table::Upper;
  std::memcpy(&bits, &lower, sizeof(bits));
  std::memcpy(&end, &upper, sizeof(end));
  double worst = 0.0;
  size_t nearest = 0, count = 0;
  for (; bits < end; bits += stride)
  {
    float v;
    std::memcpy(&v, &bits, sizeof(v));
    const double exact = std::pow((double(v) + offset) / (1.0 + offset), gamma);
    const float rounded = static_cast<float>(exact);
    const double ulp = exact < double(rounded) ? double(rounded) - double(std::nextafter(rounded, 0.0f))
                                               : double(std::nextafter(rounded, 1e30f)) - double(rounded);
    const float value = table.Evaluate(v);
    worst = std::max(worst, std::abs(double(value) - exact) / ulp);
    nearest += value == rounded;
    ++count;
  }
  return { worst, double(nearest) / double(count) };
}
} // namespace

TEST(ColorVolumeMath, PowerCurveTableWithinOneUlpOverItsRange)
{
  using Table = itk::ColorVolumeMath::PowerCurveTable;
  // The sRGB curve's power segment over every third float of [2^-5, 8) (22 million), gamma
  // curves over every 61st, each against the double power.
  const Table srgb(2.4, 0.055);
  ASSERT_TRUE(srgb.IsAccurate());
  const auto s = PowerCurveError(srgb, 2.4, 0.055, 3);
  std::cout << "sRGB curve: max " << s.first << " ulp, " << 100.0 * s.second << " % the nearest float" << std::endl;
  EXPECT_LT(s.first, 0.8);
  EXPECT_GT(s.second, 0.9);
  for (double gamma : { 0.05, 1.0 / 2.2, 1.0, 1.8, 2.2, 3.3, 4.5 })
  {
    const Table table(gamma, 0.0);
    ASSERT_TRUE(table.IsAccurate()) << gamma;
    const auto g = PowerCurveError(table, gamma, 0.0, 61);
    EXPECT_LT(g.first, 1.0) << "gamma " << gamma;
  }
  // Where the remainder is too large the table says so; and nonsense parameters.
  for (double gamma : { 4.6, 7.0, 12.0, 0.0, -1.0, std::nan("") })
  {
    EXPECT_FALSE(Table(gamma, 0.0).IsAccurate()) << gamma;
  }
  EXPECT_FALSE(Table(2.4, -0.5).IsAccurate());
  // Negative controls: a table of a gamma one part in a million off, and a gamma beyond the
  // accurate range used anyway, are each more than one ulp off somewhere.
  EXPECT_GT(PowerCurveError(Table(2.4 * (1.0 + 1e-6), 0.055), 2.4, 0.055, 61).first, 1.0);
  EXPECT_GT(PowerCurveError(Table(9.0 + 0.5, 0.0), 9.5, 0.0, 61).first, 1.0);
  // Exact where f is: the curve at 1 is 1 (white).
  EXPECT_EQ(1.0f, srgb.Evaluate(1.0f));
  EXPECT_EQ(1.0f, Table(2.2, 0.0).Evaluate(1.0f));
  EXPECT_EQ(4.0f, Table(2.0, 0.0).Evaluate(2.0f));
}

TEST(ColorVolumeMath, PhantomSinTwoPiWithin1e15OfTheSine)
{
  // The phantom's fibre sine against std::sin in long double, over arguments up to 2^20 periods
  // and the folding points (quarters and halves), and a negative control: a period 1e-12 off.
  std::mt19937_64 random(20261218);
  std::uniform_real_distribution<double> small(-3.0, 3.0), large(-1048576.0, 1048576.0);
  double worst = 0.0, worstOff = 0.0;
  const auto check = [&](double y) {
    // sin(2 pi y) = sin(2 pi r) for r = y minus its nearest integer (exact in double): the
    // reference's argument then stays small enough for long double's own rounding.
    const long double r = static_cast<long double>(y - std::nearbyint(y));
    const long double exact = std::sin(2.0L * 3.141592653589793238462643383279502884L * r);
    worst = std::max(worst, double(std::abs(itk::PhantomDetail::SinTwoPi(y) - exact)));
    worstOff = std::max(worstOff, double(std::abs(itk::PhantomDetail::SinTwoPi(y * (1.0 + 1e-12)) - exact)));
  };
  for (int i = 0; i < 1000000; ++i)
  {
    check(i % 2 ? small(random) : large(random));
  }
  for (double y : { 0.0, 0.25, -0.25, 0.5, -0.5, 0.75, 1.0, 1e6 + 0.25, std::nextafter(0.25, 1.0) })
  {
    check(y);
  }
  std::cout << "SinTwoPi: max absolute error " << worst << std::endl;
  EXPECT_LT(worst, 1e-15);
  EXPECT_GT(worstOff, 1e-12);
  EXPECT_EQ(0.0, itk::PhantomDetail::SinTwoPi(0.0));
  EXPECT_NEAR(1.0, itk::PhantomDetail::SinTwoPi(0.25), 2.3e-16);
  EXPECT_NEAR(-1.0, itk::PhantomDetail::SinTwoPi(-0.25), 2.3e-16);
}
