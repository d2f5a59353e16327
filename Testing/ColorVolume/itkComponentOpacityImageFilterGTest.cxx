/*=========================================================================
 *
 *  Tests of ComponentOpacityImageFilter (section 6.1): one L*u*v* component through a fixed
 *  window.
 *
 *=========================================================================*/
#include "itkComponentOpacityImageFilter.h"

#include "ColorVolumeTestHelpers.h"

#include <limits>

namespace
{
using LuvF = itk::Vector<float, 3>;
} // namespace

TEST(ComponentOpacityImageFilter, FixedWindows)
{
  LuvF p;
  p[0] = 50.0f;
  p[1] = 20.0f;
  p[2] = -40.0f;
  auto image = ColorVolumeTest::OnePixel(p);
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
  filter->SetInput(ColorVolumeTest::OnePixel(p));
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
