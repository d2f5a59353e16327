// Converts one white pixel to L*u*v* through the installed headers and prints it.
#include "itkRGBToLuvImageFilter.h"
#include "itkColorDistanceGradientFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkOpacityTransferImageFilter.h"
#include "itkRGBPixel.h"
#include <iostream>

int
main()
{
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  using LuvImage = itk::Image<itk::Vector<float, 3>, 3>;
  auto image = RGBImage::New();
  image->SetRegions(RGBImage::SizeType{ { 3, 3, 3 } });
  image->Allocate();
  image->FillBuffer(itk::RGBPixel<unsigned char>(255));
  auto luv = itk::RGBToLuvImageFilter<RGBImage, LuvImage>::New();
  luv->SetInput(image);
  auto gradient = itk::ColorDistanceGradientFilter<LuvImage>::New();
  gradient->SetInput(luv->GetOutput());
  auto dot = itk::GradientDotOpacityFilter<itk::Image<itk::Vector<float, 3>, 3>>::New();
  dot->SetInput(gradient->GetOutput());
  auto transfer = itk::OpacityTransferImageFilter<itk::Image<float, 3>>::New();
  transfer->SetInput(dot->GetOutput());
  transfer->Update();
  const auto p = luv->GetOutput()->GetPixel({ { 1, 1, 1 } });
  std::cout << "L*=" << p[0] << " u*=" << p[1] << " v*=" << p[2]
            << " opacity=" << transfer->GetOutput()->GetPixel({ { 1, 1, 1 } }) << std::endl;
  return (p[0] > 99.99f && transfer->GetOutput()->GetPixel({ { 1, 1, 1 } }) == 0.0f) ? 0 : 1;
}
