/*=========================================================================
 *
 *  Tests of the opacity family: OpacityTransferImageFilter (eq. 13) and
 *  ComponentOpacityImageFilter (section 6.1).
 *
 *=========================================================================*/
#include "itkOpacityTransferImageFilter.h"
#include "itkComponentOpacityImageFilter.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkRGBPixel.h"

#include "ColorVolumeTestHelpers.h"

#include <cmath>
#include <limits>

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

template <typename TPixel>
typename itk::Image<TPixel, 2>::Pointer
OnePixel(const TPixel & p)
{
  auto image = itk::Image<TPixel, 2>::New();
  image->SetRegions(typename itk::Image<TPixel, 2>::SizeType{ { 1, 1 } });
  image->Allocate();
  image->FillBuffer(p);
  return image;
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

TEST(OpacityTransferImageFilter, BadParametersThrowAtUpdate)
{
  auto filter = itk::OpacityTransferImageFilter<FloatImage2>::New();
  filter->SetInput(OnePixel(0.5f));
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

TEST(ComponentOpacityImageFilter, FixedWindows)
{
  LuvF p;
  p[0] = 50.0f;
  p[1] = 20.0f;
  p[2] = -40.0f;
  auto image = OnePixel(p);
  auto filter = itk::ComponentOpacityImageFilter<itk::Image<LuvF, 2>>::New();
  filter->SetInput(image);
  filter->Update();
  EXPECT_FLOAT_EQ(filter->GetOutput()->GetPixel({ { 0, 0 } }), 0.5f); // L* window [0, 100]

  double u[2], v[2];
  itk::ColorProfile::SRGB().ComputeLuvGamutRange(u, v);
  filter->SetComponent(1);
  filter->SetWindowToProfileGamut();
  EXPECT_EQ(filter->GetWindowMinimum(), u[0]);
  EXPECT_EQ(filter->GetWindowMaximum(), u[1]);
  filter->Update();
  EXPECT_NEAR(filter->GetOutput()->GetPixel({ { 0, 0 } }), (20.0 - u[0]) / (u[1] - u[0]), 1e-6);
  filter->SetComponent(2);
  filter->SetWindowToProfileGamut();
  filter->Update();
  EXPECT_NEAR(filter->GetOutput()->GetPixel({ { 0, 0 } }), (-40.0 - v[0]) / (v[1] - v[0]), 1e-6);
  // A user window, and clamping outside it.
  filter->SetComponent(1);
  filter->SetWindow(0.0, 40.0);
  filter->Update();
  EXPECT_FLOAT_EQ(filter->GetOutput()->GetPixel({ { 0, 0 } }), 0.5f);
  filter->SetWindow(30.0, 40.0);
  filter->Update();
  EXPECT_EQ(filter->GetOutput()->GetPixel({ { 0, 0 } }), 0.0f);
  filter->SetWindow(-10.0, 10.0);
  filter->Update();
  EXPECT_EQ(filter->GetOutput()->GetPixel({ { 0, 0 } }), 1.0f);
  // The window does not depend on the data: the same color gives the same opacity whatever else
  // the image holds.
  LuvF q = p;
  q[1] = 200.0f;
  auto two = itk::Image<LuvF, 2>::New();
  two->SetRegions(itk::Image<LuvF, 2>::SizeType{ { 2, 1 } });
  two->Allocate();
  two->SetPixel({ { 0, 0 } }, p);
  two->SetPixel({ { 1, 0 } }, q);
  filter->SetInput(two);
  filter->SetWindow(0.0, 40.0);
  filter->Update();
  EXPECT_FLOAT_EQ(filter->GetOutput()->GetPixel({ { 0, 0 } }), 0.5f);
}

TEST(ComponentOpacityImageFilter, BadParametersThrowAtUpdate)
{
  LuvF p;
  p.Fill(1.0f);
  auto filter = itk::ComponentOpacityImageFilter<itk::Image<LuvF, 2>>::New();
  filter->SetInput(OnePixel(p));
  filter->SetWindow(5.0, 5.0);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "ComponentOpacityImageFilter", "zero or negative width", "5");
  filter->SetWindow(0.0, std::numeric_limits<double>::infinity());
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "WindowMaximum", "inf");
  filter->SetWindow(0.0, 1.0);
  filter->SetComponent(3);
  COLORVOL_EXPECT_ITK_EXCEPTION(filter->Update(), "ComponentOpacityImageFilter", "Component", "3");
}

TEST(ComponentOpacityImageFilter, ObjectBasics)
{
  auto filter = itk::ComponentOpacityImageFilter<itk::Image<LuvF, 3>>::New();
  EXPECT_STREQ(filter->GetNameOfClass(), "ComponentOpacityImageFilter");
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetComponent(2));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetWindowMinimum(-3.0));
  COLORVOL_EXPECT_MTIME_BUMP(filter, SetWindowMaximum(3.0));
  std::ostringstream os;
  filter->Print(os);
  EXPECT_NE(os.str().find("Component: 2"), std::string::npos);
  EXPECT_NE(os.str().find("WindowMinimum: -3"), std::string::npos);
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
