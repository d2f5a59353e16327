/*=========================================================================
 *
 *  Tests of the fast cube roots (itkColorVolumeFastMath.h): under one ulp over their ranges.
 *
 *=========================================================================*/
#include "itkColorVolumeMath.h"
#include "itkLuvToRGBImageFilter.h"
#include "itkRGBToLuvImageFilter.h"

#include "ColorVolumeTestHelpers.h"
#include "LuvTestHelpers.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <utility>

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
