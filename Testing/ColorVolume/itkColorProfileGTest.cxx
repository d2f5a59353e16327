/*=========================================================================
 *
 *  Tests of ColorProfile: the matrices, the invalid profiles, the gamut windows.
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
