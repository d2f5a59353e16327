/*=========================================================================
 *
 *  Pixel types with the wrong number of components are compile-time errors (static_assert), not
 *  run-time ones: the filters take fixed-length pixels, so the count is part of the type. CTest
 *  compiles this file once per case (-DCOLORVOL_CASE=N, -fsyntax-only) and expects the failure
 *  with the static_assert's message; case 0 is the negative control and must compile.
 *
 *=========================================================================*/
#include "itkColorDistanceGradientFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkRGBPixel.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkVector.h"

int
main()
{
#if COLORVOL_CASE == 0
  // Correct types.
  auto luv =
    itk::RGBToLuvImageFilter<itk::Image<itk::RGBPixel<unsigned char>, 3>, itk::Image<itk::Vector<float, 3>, 3>>::New();
  auto dot = itk::GradientDotOpacityFilter<itk::Image<itk::CovariantVector<float, 3>, 3>, itk::Image<float, 3>>::New();
#elif COLORVOL_CASE == 1
  // Two-component input to RGB to L*u*v*.
  auto luv =
    itk::RGBToLuvImageFilter<itk::Image<itk::Vector<float, 2>, 3>, itk::Image<itk::Vector<float, 3>, 3>>::New();
#elif COLORVOL_CASE == 2
  // A 2-component gradient image for a 3-D volume.
  auto gradient =
    itk::ColorDistanceGradientFilter<itk::Image<itk::Vector<float, 3>, 3>, itk::Image<itk::Vector<float, 2>, 3>>::New();
#elif COLORVOL_CASE == 3
  // Four-component (RGBA) output from RGB to L*u*v*.
  auto luv =
    itk::RGBToLuvImageFilter<itk::Image<itk::RGBPixel<unsigned char>, 3>, itk::Image<itk::Vector<float, 4>, 3>>::New();
#endif
  return 0;
}
