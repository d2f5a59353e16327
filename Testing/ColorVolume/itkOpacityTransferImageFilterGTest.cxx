/*=========================================================================
 *
 *  Tests of OpacityTransferImageFilter (eq. 13), alone and after ComponentOpacityImageFilter.
 *
 *=========================================================================*/
#include "itkOpacityTransferImageFilter.h"
#include "itkComponentOpacityImageFilter.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkRGBPixel.h"

#include "ColorVolumeTestHelpers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace
{
using FloatImage2 = itk::Image<float, 2>;
using FloatImage3 = itk::Image<float, 3>;
using LuvF = itk::Vector<float, 3>;

float
Transfer(float alpha, double scale, double exponent)
{
  auto image = FloatImage2::New();
  image->SetRegions(FloatImage2::SizeType{ { 1, 1 } });
  image->Allocate();
  image->FillBuffer(alpha);
  auto filter = itk::OpacityTransferImageFilter<FloatImage2>::New();
  filter->SetInput(image);
  filter->SetScale(scale);
  filter->SetExponent(exponent);
  filter->Update();
  return filter->GetOutput()->GetPixel({ { 0, 0 } });
}

} // namespace

TEST(OpacityTransferImageFilter, Equation13)
{
  EXPECT_FLOAT_EQ(Transfer(0.3f, 1.0, 1.0), 0.3f);
  EXPECT_FLOAT_EQ(Transfer(0.25f, 2.0, 2.0), 0.25f);                                 // (0.5)^2
  EXPECT_FLOAT_EQ(Transfer(0.1f, 2.5, 0.5), static_cast<float>(std::sqrt(0.25)));    // (0.25)^0.5
  EXPECT_FLOAT_EQ(Transfer(0.2f, 1.0, 1.2), static_cast<float>(std::pow(0.2, 1.2))); // Fig. 11a's exponent
  EXPECT_FLOAT_EQ(Transfer(30.0f, 0.01, 0.7), static_cast<float>(std::pow(0.3, 0.7)));
  // Larger exponent, sharper fall-off: below 1 the opacity drops.
  EXPECT_LT(Transfer(0.5f, 1.0, 1.3), Transfer(0.5f, 1.0, 0.7));
  // Clamped to [0, 1].
  EXPECT_EQ(Transfer(0.6f, 2.0, 1.0), 1.0f);
  EXPECT_EQ(Transfer(1e30f, 1.0, 0.5), 1.0f);
  EXPECT_EQ(Transfer(-0.5f, 1.0, 0.5), 0.0f); // never pow of a negative
  EXPECT_EQ(Transfer(0.0f, 1.0, 0.5), 0.0f);
  EXPECT_EQ(Transfer(0.5f, 0.0, 1.0), 0.0f);
  // Non-finite input: NaN is transparent, +Inf opaque, -Inf transparent.
  EXPECT_EQ(Transfer(std::numeric_limits<float>::quiet_NaN(), 1.0, 1.0), 0.0f);
  EXPECT_EQ(Transfer(std::numeric_limits<float>::infinity(), 1.0, 2.0), 1.0f);
  EXPECT_EQ(Transfer(-std::numeric_limits<float>::infinity(), 1.0, 2.0), 0.0f);
}

TEST(OpacityTransferImageFilter, EveryVoxelOfLongLinesWithinHalfAnUlpOfThePower)
{
  // 997 x 61 voxels (lines with vector bodies and tails) of alpha over 2^-149 ... 2^30, the hard
  // values among them (0, -0, denormals, NaN, +-Inf, 1 / scale and its neighbours), on 1 and 2
  // threads: each voxel within half an ulp of clamp((alpha * scale)^exponent, 0, 1) in long
  // double, the float that std::pow in double gives (or for a value within 1e-13 of a tie one
  // float beside it), and the functor's value for one voxel the filter's.
  using Functor = itk::Functor::OpacityTransfer<float, float>;
  auto image = FloatImage2::New();
  image->SetRegions(FloatImage2::SizeType{ { 997, 61 } });
  image->Allocate();
  const double scale = 0.37;
  std::mt19937 random(13);
  std::uniform_real_distribution<float> mantissa(1.0f, 2.0f);
  float * a = image->GetBufferPointer();
  const size_t n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  for (size_t i = 0; i < n; ++i)
  {
    a[i] = std::ldexp(mantissa(random), int(random() % 180) - 150);
  }
  const float hard[] = { 0.0f,
                         -0.0f,
                         1e-45f,
                         1e-40f,
                         std::numeric_limits<float>::quiet_NaN(),
                         std::numeric_limits<float>::infinity(),
                         -std::numeric_limits<float>::infinity(),
                         -1.0f,
                         float(1.0 / scale),
                         std::nextafter(float(1.0 / scale), 0.0f),
                         std::nextafter(float(1.0 / scale), 10.0f),
                         1.0f };
  for (size_t i = 0; i < sizeof(hard) / sizeof(hard[0]); ++i)
  {
    a[i * 101] = hard[i];
  }
  for (double exponent : { 1.0, 1.5, 0.3, 7.0 })
  {
    for (int threads : { 1, 2 })
    {
      auto filter = itk::OpacityTransferImageFilter<FloatImage2>::New();
      filter->SetInput(image);
      filter->SetScale(scale);
      filter->SetExponent(exponent);
      filter->SetNumberOfWorkUnits(threads);
      filter->Update();
      const float * out = filter->GetOutput()->GetBufferPointer();
      Functor functor;
      functor.SetScale(scale);
      functor.SetExponent(exponent);
      size_t beside = 0;
      for (size_t i = 0; i < n; ++i)
      {
        const long double v = static_cast<long double>(a[i]) * static_cast<long double>(scale);
        const long double exact =
          !(v > 0.0L) ? 0.0L : (v >= 1.0L ? 1.0L : std::pow(v, static_cast<long double>(exponent)));
        const float nearest = static_cast<float>(exact);
        ASSERT_FALSE(std::isnan(out[i])) << a[i];
        ASSERT_EQ(out[i], functor(a[i])) << a[i];
        // Within half an ulp of the exact value (and 1e-6 ulp for the double rounding of
        // double -> float).
        const long double ulp = std::max(std::nextafter(nearest, 2.0f) - nearest, 0x1p-149f);
        ASSERT_LE(std::abs(static_cast<long double>(out[i]) - exact), 0.500001L * ulp)
          << a[i] << " * " << scale << " ^ " << exponent << " gave " << out[i];
        // The old formula in double with std::pow: the same float, or for a value within 1e-13
        // of a tie one ulp beside it.
        const double d = static_cast<double>(a[i]) * scale;
        const float old = !(d > 0.0) ? 0.0f : (d >= 1.0 ? 1.0f : float(std::min(std::pow(d, exponent), 1.0)));
        if (out[i] != old)
        {
          ++beside;
          ASSERT_EQ(std::nextafter(out[i], old), old) << a[i] << " * " << scale << " ^ " << exponent;
        }
      }
      EXPECT_LE(beside, size_t(2)) << "exponent " << exponent;
    }
  }
  // Negative control: an exponent 1e-5 off breaks the half-ulp bound.
  auto off = itk::OpacityTransferImageFilter<FloatImage2>::New();
  off->SetInput(image);
  off->SetScale(scale);
  off->SetExponent(1.5 * (1.0 + 1e-5));
  off->Update();
  size_t outside = 0;
  for (size_t i = 0; i < n; ++i)
  {
    const long double v = static_cast<long double>(a[i]) * static_cast<long double>(scale);
    const long double exact = !(v > 0.0L) ? 0.0L : (v >= 1.0L ? 1.0L : std::pow(v, 1.5L));
    const float nearest = static_cast<float>(exact);
    const long double ulp = std::max(std::nextafter(nearest, 2.0f) - nearest, 0x1p-149f);
    outside += std::abs(static_cast<long double>(off->GetOutput()->GetBufferPointer()[i]) - exact) > 0.500001L * ulp;
  }
  EXPECT_GT(outside, n / 10);
}

TEST(OpacityTransferImageFilter, BadParametersThrowAtUpdate)
{
  auto filter = itk::OpacityTransferImageFilter<FloatImage2>::New();
  filter->SetInput(ColorVolumeTest::OnePixel(0.5f));
  filter->SetExponent(0.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "OpacityTransferImageFilter", "Exponent", "got 0");
  filter->SetExponent(-1.5);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "OpacityTransferImageFilter", "Exponent", "-1.5");
  filter->SetExponent(std::numeric_limits<double>::quiet_NaN());
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "Exponent", "nan");
  filter->SetExponent(1.0);
  filter->SetScale(std::numeric_limits<double>::infinity());
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "OpacityTransferImageFilter", "Scale", "inf");
  filter->SetScale(-2.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "Scale", "-2");
  filter->SetScale(2.0);
  EXPECT_NO_THROW(filter->Update());
  EXPECT_EQ(filter->GetOutput()->GetPixel({ { 0, 0 } }), 1.0f);
}

TEST(OpacityTransferImageFilter, ObjectBasics)
{
  auto filter = itk::OpacityTransferImageFilter<FloatImage3>::New();
  EXPECT_STREQ(filter->GetNameOfClass(), "OpacityTransferImageFilter");
  EXPECT_EQ(filter->GetScale(), 1.0);
  EXPECT_EQ(filter->GetExponent(), 1.0);
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetScale(3.0));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetExponent(0.9));
  std::ostringstream os;
  filter->Print(os);
  EXPECT_NE(os.str().find("Scale: 3"), std::string::npos) << os.str();
  EXPECT_NE(os.str().find("Exponent: 0.9"), std::string::npos) << os.str();
}

TEST(OpacityFilters, ThreadAndStreamInvariance2D)
{
  COLORVOL_REQUIRE_DATA(path, "visible-woman/VisibleWomanHeadSlice.png");
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;
  using LuvImage = itk::Image<LuvF, 2>;
  auto image = ColorVolumeTest::ReadImage<RGBImage>(path);
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(image);
  auto component = itk::ComponentOpacityImageFilter<LuvImage>::New();
  component->SetInput(luv->GetOutput());
  component->SetComponent(1);
  component->SetWindowToProfileGamut();
  auto componentOut = ColorVolumeTest::ExpectThreadAndStreamInvariance(component.GetPointer());
  auto transfer = itk::OpacityTransferImageFilter<FloatImage2>::New();
  transfer->SetInput(component->GetOutput());
  transfer->SetScale(1.5);
  transfer->SetExponent(0.7);
  auto out = ColorVolumeTest::ExpectThreadAndStreamInvariance(transfer.GetPointer());
  // Every value in [0, 1] and equal to eq. 13 of the component opacity.
  for (size_t i = 0; i < out->GetBufferedRegion().GetNumberOfPixels(); ++i)
  {
    const double a = componentOut->GetBufferPointer()[i];
    ASSERT_NEAR(out->GetBufferPointer()[i], std::min(1.0, std::pow(std::max(0.0, a * 1.5), 0.7)), 1e-6);
  }
}

TEST(OpacityFilters, ThreadAndStreamInvariance3D)
{
  COLORVOL_REQUIRE_DATA(path, "vhf-orbit/VHFColor.mhd");
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  using LuvImage = itk::Image<LuvF, 3>;
  auto image = ColorVolumeTest::ReadImage<RGBImage>(path);
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(image);
  auto component = itk::ComponentOpacityImageFilter<LuvImage>::New();
  component->SetInput(luv->GetOutput());
  ColorVolumeTest::ExpectThreadAndStreamInvariance(component.GetPointer(), 3);
  auto transfer = itk::OpacityTransferImageFilter<FloatImage3>::New();
  transfer->SetInput(component->GetOutput());
  transfer->SetExponent(1.3);
  ColorVolumeTest::ExpectThreadAndStreamInvariance(transfer.GetPointer(), 3);
  ColorVolumeTest::ExpectProgressReported(transfer.GetPointer());
  // A composite runs its internal ITK filters only when its input or parameters change: a fresh
  // one reports its internal filters' progress.
  auto fresh = itk::ComponentOpacityImageFilter<LuvImage>::New();
  fresh->SetInput(luv->GetOutput());
  ColorVolumeTest::ExpectProgressReported(fresh.GetPointer());
}

namespace
{
/** Scales and exponents for the table power: the benchmark's, Fig. 11a's, small and large
 * exponents, a scale that puts 1 / scale above float's range. */
const std::pair<double, double> TablePowerCases[] = { { 0.02, 1.5 }, { 1.0, 1.2 }, { 0.37, 0.3 },
                                                      { 2.5, 2.5 },  { 3.0, 4.5 }, { 1e-40, 0.7 } };

/** Floats over (0, t) (t the smallest float whose scaled value reaches 1), log-uniform. */
std::vector<float>
RandomInside(double scale, size_t n, unsigned int seed)
{
  std::mt19937 random(seed);
  const double top = std::min(std::log2(1.0 / scale), 127.9);
  std::uniform_real_distribution<double> exponent(-149.0, top);
  std::vector<float> x(n);
  for (auto & v : x)
  {
    v = static_cast<float>(std::exp2(exponent(random)));
  }
  return x;
}
} // namespace

TEST(OpacityTransferPower, TablesWithinTheirWindowOfTheExactPower)
{
  // The tables' double value (as the vector lanes compute it) within the stated window of the
  // exact power in long double for every normal alpha and normal result, the test's accepted
  // values and rejected ones alike; and the window is not loose: the largest error is more than
  // a 256th of it.
  for (const auto & c : TablePowerCases)
  {
    const itk::ColorVolumeMath::OpacityTransferPower power(c.first, c.second);
    ASSERT_TRUE(power.IsUsable()) << c.first << " ^ " << c.second;
    ASSERT_LE(power.GetWindow(), 0x1p-32);
    const auto x = RandomInside(c.first, 200000, 7);
    double worst = 0.0;
    size_t rejected = 0, checked = 0;
    for (float v : x)
    {
      const long double a = static_cast<long double>(v) * static_cast<long double>(c.first);
      if (!(a < 1.0L))
      {
        continue;
      }
      const long double exact = std::pow(a, static_cast<long double>(c.second));
      bool reject = false;
      const double value = power.Evaluate(v, reject);
      if (exact < 0x1p-126L || v < 0x1p-126f)
      {
        // Float's subnormals (results or alphas) are FastPow's.
        EXPECT_TRUE(reject) << v;
        continue;
      }
      rejected += reject;
      ++checked;
      const double relative = static_cast<double>(std::fabs(static_cast<long double>(value) - exact) / exact);
      worst = std::max(worst, relative);
      ASSERT_LE(relative, power.GetWindow()) << v << " * " << c.first << " ^ " << c.second;
    }
    EXPECT_GT(checked, size_t(20000));
    EXPECT_GT(worst, power.GetWindow() / 256.0) << "the window is far looser than the error";
    if (c.second == 1.5)
    {
      // The documented rate of the rounding test (about one in 4,500), which the speed rests on.
      EXPECT_LT(double(rejected) / double(checked), 1e-3);
    }
  }
  // Out of the tables' domain: the filters keep FastPow's loop.
  EXPECT_FALSE(itk::ColorVolumeMath::OpacityTransferPower(0.5, 1.0).IsUsable());
  EXPECT_FALSE(itk::ColorVolumeMath::OpacityTransferPower(0.5, 7.0).IsUsable()); // the series converges slowly
  EXPECT_FALSE(itk::ColorVolumeMath::OpacityTransferPower(0.0, 1.5).IsUsable());
  EXPECT_FALSE(itk::ColorVolumeMath::OpacityTransferPower(1e300, 1.5).IsUsable());
}

TEST(OpacityTransferPower, LinesTheSameFloatsAsThePower)
{
  // TransferLine (the filters' line: the tables on AVX-512) against the functor's own power for
  // every voxel, bit for bit: lines of 1 to 1,500 values (vector bodies, tails, several
  // chunks), in place and not, the hard values among random ones (0, -0, NaN, +-Inf,
  // subnormals, t and its neighbours, values whose power is subnormal or underflows).
  namespace M = itk::ColorVolumeMath;
  const bool tables = M::GetInstructionSet() == M::InstructionSet::AVX512;
  for (const auto & c : TablePowerCases)
  {
    itk::Functor::OpacityTransfer<float, float> functor;
    functor.SetScale(c.first);
    functor.SetExponent(c.second);
    const float t = static_cast<float>(1.0 / c.first);
    const float hard[] = { 0.0f,
                           -0.0f,
                           std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::infinity(),
                           -std::numeric_limits<float>::infinity(),
                           -1.0f,
                           1e-45f,
                           1e-40f,
                           0x1p-126f,
                           std::nextafter(0x1p-126f, 0.0f),
                           t,
                           std::nextafter(t, 0.0f),
                           std::nextafter(t, HUGE_VALF),
                           std::numeric_limits<float>::max(),
                           1.0f };
    for (size_t length :
         { size_t(1), size_t(15), size_t(16), size_t(17), size_t(511), size_t(512), size_t(513), size_t(1500) })
    {
      auto x = RandomInside(c.first, length, static_cast<unsigned int>(length));
      for (size_t i = 0; i < sizeof(hard) / sizeof(hard[0]) && i * 7 < length; ++i)
      {
        x[i * 7] = hard[i];
      }
      std::vector<float> out(length), inPlace = x;
      functor.TransferLine(x.data(), out.data(), length);
      functor.TransferLine(inPlace.data(), inPlace.data(), length);
      for (size_t i = 0; i < length; ++i)
      {
        const float expected = functor(x[i]);
        ASSERT_EQ(0, std::memcmp(&expected, &out[i], sizeof(float)))
          << x[i] << " * " << c.first << " ^ " << c.second << ": " << out[i] << " against " << expected;
        ASSERT_EQ(0, std::memcmp(&expected, &inPlace[i], sizeof(float))) << x[i] << " in place";
      }
    }
  }
  if (!tables)
  {
    GTEST_SKIP() << "no AVX-512 here: the lines above took FastPow's loop";
  }
  // Many values whose powers are normal floats (alpha * scale above 2^-84), so that the rounding
  // test rejects some (about 900 of 4 million): each rejected lane is recomputed, and every
  // value is the functor's.
  const itk::ColorVolumeMath::OpacityTransferPower power(0.02, 1.5);
  std::vector<float> x(size_t(1) << 22);
  std::mt19937 random(11);
  std::uniform_real_distribution<double> exponent(-84.0 + std::log2(50.0), std::log2(50.0));
  for (auto & v : x)
  {
    v = static_cast<float>(std::exp2(exponent(random)));
  }
  std::vector<float> out(x.size());
  size_t recomputed = 0;
  power.Run(x.data(), out.data(), x.size(), [&recomputed](float a) {
    ++recomputed;
    return itk::Functor::OpacityTransfer<float, float>::Power(static_cast<double>(a), 0.02, 1.5);
  });
  EXPECT_GT(recomputed, size_t(100));
  EXPECT_LT(recomputed, x.size() / 1000);
  itk::Functor::OpacityTransfer<float, float> functor;
  functor.SetScale(0.02);
  functor.SetExponent(1.5);
  size_t differ = 0;
  for (size_t i = 0; i < x.size(); ++i)
  {
    const float expected = functor(x[i]);
    differ += std::memcmp(&expected, &out[i], sizeof(float)) != 0;
  }
  EXPECT_EQ(differ, size_t(0));
  // Negative control: tables for an exponent 1e-9 off give other floats for some values, so the
  // bit comparison above can fail.
  const itk::ColorVolumeMath::OpacityTransferPower off(0.02, 1.5 * (1.0 + 1e-9));
  off.Run(x.data(), out.data(), x.size(), [](float a) {
    return itk::Functor::OpacityTransfer<float, float>::Power(static_cast<double>(a), 0.02, 1.5 * (1.0 + 1e-9));
  });
  differ = 0;
  for (size_t i = 0; i < x.size(); ++i)
  {
    const float expected = functor(x[i]);
    differ += std::memcmp(&expected, &out[i], sizeof(float)) != 0;
  }
  EXPECT_GT(differ, size_t(100));
}
