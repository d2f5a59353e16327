/*=========================================================================
 *
 *  Tests of PhotographicTransferFunction: the 11 transfer functions by name and what each needs
 *  (section 5: components; section 6: gradient magnitudes; section 7: eq. 16-18 dot products).
 *
 *=========================================================================*/
#include "itkPhotographicTransferFunction.h"

#include "gtest/gtest.h"

#include <set>
#include <sstream>

namespace
{
using TF = itk::PhotographicTransferFunctionEnums::TransferFunction;
namespace P = itk::PhotographicTransferFunction;
} // namespace

TEST(PhotographicTransferFunction, NamesRoundTripAndUnknownNamesAreRejected)
{
  ASSERT_EQ(P::All().size(), 11u);
  ASSERT_EQ(P::Names().size(), 11u);
  EXPECT_EQ(std::set<std::string>(P::Names().begin(), P::Names().end()).size(), 11u); // distinct
  for (const TF tf : P::All())
  {
    TF back = TF::L;
    ASSERT_TRUE(P::FromName(P::Name(tf), back)) << P::Name(tf);
    EXPECT_EQ(back, tf);
  }
  TF untouched = TF::LuvDot18;
  for (const char * bad : { "", "l", "luv-dot19", "rgb-grad ", "LuvGradient" })
  {
    EXPECT_FALSE(P::FromName(bad, untouched)) << '"' << bad << '"';
  }
  EXPECT_EQ(untouched, TF::LuvDot18);
  EXPECT_STREQ(P::Name(static_cast<TF>(11)), "INVALID");
  std::ostringstream os;
  os << TF::RGBDot17;
  EXPECT_EQ(os.str(), "itk::PhotographicTransferFunctionEnums::TransferFunction::rgb-dot17");
}

TEST(PhotographicTransferFunction, WhatEachFunctionNeeds)
{
  struct Expected
  {
    const char * name;
    bool gradient, rgb, dots;
    unsigned int equation, radius;
    double scale, window;
    const char * feature;
    const char * figure;
  };
  const Expected expected[] = {
    { "L", false, false, false, 0, 0, 1.0, 1.0, "L", "Fig. 2b" },
    { "u", false, false, false, 0, 0, 1.0, 1.0, "u", "Fig. 2c" },
    { "v", false, false, false, 0, 0, 1.0, 1.0, "v", "Fig. 2d" },
    { "rgb-grad", true, true, false, 0, 1, 1.0 / 120, 256.0, "rgb_gradient_magnitude", "Fig. 6a" },
    { "luv-grad", true, false, false, 0, 1, 1.0 / 40, 128.0, "luv_gradient_magnitude", "Fig. 6b" },
    { "rgb-dot16", true, true, true, 16, 2, 1.0, 2.0, "rgb_dot_eq16", "Fig. 8 (eq. 16)" },
    { "rgb-dot17", true, true, true, 17, 2, 1.0 / 120, 256.0, "rgb_dot_eq17", "Fig. 8 (eq. 17)" },
    { "rgb-dot18", true, true, true, 18, 2, 1.0 / 120, 256.0, "rgb_dot_eq18", "Fig. 8a" },
    { "luv-dot16", true, false, true, 16, 2, 1.0, 2.0, "luv_dot_eq16", "Fig. 8 (eq. 16)" },
    { "luv-dot17", true, false, true, 17, 2, 1.0 / 40, 128.0, "luv_dot_eq17", "Fig. 8 (eq. 17)" },
    { "luv-dot18", true, false, true, 18, 2, 1.0 / 40, 128.0, "luv_dot_eq18", "Fig. 8b" },
  };
  for (const Expected & e : expected)
  {
    TF tf = TF::L;
    ASSERT_TRUE(P::FromName(e.name, tf)) << e.name;
    EXPECT_EQ(P::UsesGradient(tf), e.gradient) << e.name;
    EXPECT_EQ(P::UsesRGBGradient(tf), e.rgb) << e.name;
    EXPECT_EQ(P::UsesDotProducts(tf), e.dots) << e.name;
    EXPECT_EQ(P::DotEquation(tf), e.equation) << e.name;
    EXPECT_EQ(P::StencilRadius(tf), e.radius) << e.name;
    EXPECT_DOUBLE_EQ(P::DefaultScale(tf), e.scale) << e.name;
    EXPECT_DOUBLE_EQ(P::DisplayWindow(tf), e.window) << e.name;
    EXPECT_EQ(P::FeatureName(tf), e.feature) << e.name;
    EXPECT_STREQ(P::Figure(tf), e.figure) << e.name;
  }
}
