/*=========================================================================
 *
 *  The C++ side of the Python package's tests: each command runs one filter on a MetaImage the
 *  test wrote (read by ITK's own reader) and writes its output uncompressed, so that the tests
 *  compare the bindings with the filters run from C++, not with themselves.
 *
 *    ColorVolPythonReference luv IN OUT PROFILE            (RGB of uint8, uint16 or float)
 *    ColorVolPythonReference rgb IN OUT PROFILE TYPE       (L*u*v* float to uint8|uint16|float)
 *    ColorVolPythonReference gradient IN OUT USE_SPACING W0 W1 W2
 *    ColorVolPythonReference dot IN OUT MODE               (16, 17 or 18)
 *    ColorVolPythonReference opacity IN OUT TF SCALE EXPONENT [R G B TOLERANCE]
 *    ColorVolPythonReference render RGB OPACITY OUT VIEW SIZE SHADING
 *
 *=========================================================================*/
#include "itkColorDistanceGradientFilter.h"
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkGradientDotOpacityFilter.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkLuvToRGBImageFilter.h"
#include "itkPhotographicOpacityImageFilter.h"
#include "itkRGBToLuvImageFilter.h"

#include <cstdlib>
#include <iostream>
#include <string>

namespace
{
using Luv = itk::Image<itk::Vector<float, 3>, 3>;
using Scalar = itk::Image<float, 3>;

template <typename TImage>
typename TImage::Pointer
Read(const std::string & path)
{
  auto reader = itk::ImageFileReader<TImage>::New();
  reader->SetFileName(path);
  reader->Update();
  return reader->GetOutput();
}

template <typename TImage>
void
Write(const TImage * image, const std::string & path)
{
  auto writer = itk::ImageFileWriter<TImage>::New();
  writer->SetInput(image);
  writer->SetFileName(path);
  writer->UseCompressionOff();
  writer->Update();
}

itk::ColorProfile
Profile(const std::string & name)
{
  return name == "ntsc1953"          ? itk::ColorProfile::NTSC1953()
         : name == "ntsc1953-linear" ? itk::ColorProfile::NTSC1953Linear()
                                     : itk::ColorProfile::SRGB();
}

itk::IOComponentEnum
ComponentOf(const std::string & path)
{
  auto io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::ImageIOFactory::IOFileModeEnum::ReadMode);
  io->SetFileName(path);
  io->ReadImageInformation();
  return io->GetComponentType();
}

template <typename T>
void
ToLuv(char * argv[])
{
  using RGB = itk::Image<itk::RGBPixel<T>, 3>;
  auto filter = itk::RGBToLuvImageFilter<RGB, Luv>::New();
  filter->SetInput(Read<RGB>(argv[2]));
  filter->SetProfile(Profile(argv[4]));
  filter->Update();
  Write(filter->GetOutput(), argv[3]);
}

template <typename T>
void
ToRGB(char * argv[])
{
  using RGB = itk::Image<itk::RGBPixel<T>, 3>;
  auto filter = itk::LuvToRGBImageFilter<Luv, RGB>::New();
  filter->SetInput(Read<Luv>(argv[2]));
  filter->SetProfile(Profile(argv[4]));
  filter->Update();
  Write(filter->GetOutput(), argv[3]);
}

template <typename T>
void
Opacity(int argc, char * argv[])
{
  using RGB = itk::Image<itk::RGBPixel<T>, 3>;
  auto filter = itk::PhotographicOpacityImageFilter<RGB, Scalar>::New();
  filter->SetInput(Read<RGB>(argv[2]));
  filter->SetTransferFunctionByName(argv[4]);
  if (std::string(argv[5]) != "default")
  {
    filter->SetScale(std::atof(argv[5]));
  }
  filter->SetExponent(std::atof(argv[6]));
  if (argc > 10)
  {
    itk::RGBPixel<unsigned char> b;
    for (int k = 0; k < 3; ++k)
    {
      b[k] = static_cast<unsigned char>(std::atoi(argv[7 + k]));
    }
    filter->SetBackgroundRGB(b);
    filter->SetBackgroundTolerance(std::atof(argv[10]));
    filter->SuppressBackgroundOn();
  }
  filter->Update();
  Write(filter->GetOutput(), argv[3]);
}

template <typename TColor>
void
Render(char * argv[])
{
  using Caster = itk::ColorVolumeRayCastImageFilter<TColor, Scalar, itk::Image<itk::RGBAPixel<float>, 2>>;
  auto caster = Caster::New();
  caster->SetColorImage(Read<TColor>(argv[2]));
  caster->SetOpacityImage(Read<Scalar>(argv[3]));
  const std::string view = argv[5];
  caster->SetView(view == "superior"   ? Caster::ViewEnum::Superior
                  : view == "anterior" ? Caster::ViewEnum::Anterior
                                       : Caster::ViewEnum::Left);
  const auto size = static_cast<itk::SizeValueType>(std::atoi(argv[6]));
  caster->SetOutputSize({ { size, size } });
  caster->SetShading(std::string(argv[7]) == "on");
  caster->Update();
  Write(caster->GetOutput(), argv[4]);
}
} // namespace

int
main(int argc, char * argv[])
{
  try
  {
    const std::string command = argc > 1 ? argv[1] : "";
    if (command == "luv" && argc == 5)
    {
      const auto c = ComponentOf(argv[2]);
      c == itk::IOComponentEnum::UCHAR    ? ToLuv<unsigned char>(argv)
      : c == itk::IOComponentEnum::USHORT ? ToLuv<unsigned short>(argv)
                                          : ToLuv<float>(argv);
    }
    else if (command == "rgb" && argc == 6)
    {
      const std::string type = argv[5];
      type == "uint8"    ? ToRGB<unsigned char>(argv)
      : type == "uint16" ? ToRGB<unsigned short>(argv)
                         : ToRGB<float>(argv);
    }
    else if (command == "gradient" && argc == 8)
    {
      using Input = itk::Image<itk::Vector<float, 3>, 3>;
      auto filter = itk::ColorDistanceGradientFilter<Input, Luv>::New();
      filter->SetInput(Read<Input>(argv[2]));
      filter->SetUseImageSpacing(std::string(argv[4]) == "1");
      itk::FixedArray<double, 3> w;
      for (int k = 0; k < 3; ++k)
      {
        w[k] = std::atof(argv[5 + k]);
      }
      filter->SetChannelWeights(w);
      filter->Update();
      Write(filter->GetOutput(), argv[3]);
    }
    else if (command == "dot" && argc == 5)
    {
      using Mode = itk::GradientDotOpacityFilterEnums::Mode;
      auto filter = itk::GradientDotOpacityFilter<Luv, Scalar>::New();
      filter->SetInput(Read<Luv>(argv[2]));
      const int eq = std::atoi(argv[4]);
      filter->SetMode(eq == 16   ? Mode::AngularDifference
                      : eq == 17 ? Mode::WeightedAngularDifference
                                 : Mode::WeightedAlignment);
      filter->Update();
      Write(filter->GetOutput(), argv[3]);
    }
    else if (command == "opacity" && (argc == 7 || argc == 11))
    {
      const auto c = ComponentOf(argv[2]);
      c == itk::IOComponentEnum::UCHAR    ? Opacity<unsigned char>(argc, argv)
      : c == itk::IOComponentEnum::USHORT ? Opacity<unsigned short>(argc, argv)
                                          : Opacity<float>(argc, argv);
    }
    else if (command == "render" && argc == 8)
    {
      ComponentOf(argv[2]) == itk::IOComponentEnum::UCHAR ? Render<itk::Image<itk::RGBPixel<unsigned char>, 3>>(argv)
                                                          : Render<itk::Image<itk::RGBPixel<float>, 3>>(argv);
    }
    else
    {
      std::cerr << "ColorVolPythonReference: unknown command or wrong arguments\n";
      return 2;
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "ColorVolPythonReference: " << e.GetDescription() << "\n";
    return 1;
  }
  return 0;
}
