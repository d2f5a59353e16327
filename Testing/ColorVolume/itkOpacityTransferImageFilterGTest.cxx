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
