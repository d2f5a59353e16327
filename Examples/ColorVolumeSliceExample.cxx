/*=========================================================================
 *
 *  ColorVolumeSliceExample: the paper's Fig. 2, 6 and 8 on one photographic slice.
 *
 *  Reads an RGB slice (any format ITK reads) and writes into OUTDIR the L*, u*, v* component
 *  opacities, the RGB and L*u*v* color distance gradient magnitudes (eq. 14, 15) and the L*u*v*
 *  gradient dot product opacity (eq. 18), each as an 8-bit PNG through its fixed display window,
 *  plus the float L*u*v* gradient magnitude as MetaImage.
 *
 *  Usage: ColorVolumeSliceExample INPUT OUTDIR
 *  Exit codes: 0 ok, 1 failure (unreadable input, unwritable output), 2 usage.
 *
 *=========================================================================*/
#include "itkAtomicImageFileWriter.h"
#include "itkImageFileReader.h"
#include "itkIntensityWindowingImageFilter.h"
#include "itkPhotographicFeatureImageFilter.h"

#include <iostream>
#include <string>
#include <sys/stat.h>

namespace
{
using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;
using FloatImage = itk::Image<float, 2>;
using ByteImage = itk::Image<unsigned char, 2>;
using TF = itk::PhotographicTransferFunctionEnums::TransferFunction;
} // namespace

int
main(int argc, char * argv[])
{
  if (argc != 3 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")
  {
    std::cerr << "usage: " << argv[0] << " INPUT OUTDIR\n"
              << "  writes L*, u*, v* component images, RGB and L*u*v* gradient magnitudes and the eq. 18\n"
              << "  dot product opacity of the RGB slice INPUT into the folder OUTDIR\n";
    return argc == 2 ? 0 : 2;
  }
  const std::string input = argv[1];
  const std::string outdir = argv[2];
  auto reader = itk::ImageFileReader<RGBImage>::New();
  reader->SetFileName(input);
  try
  {
    reader->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "ColorVolumeSliceExample: cannot read input '" << input << "': " << e.GetDescription() << "\n";
    return 1;
  }
  struct stat st;
  if (::stat(outdir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
  {
    std::cerr << "ColorVolumeSliceExample: output folder '" << outdir << "' does not exist\n";
    return 1;
  }
  namespace P = itk::PhotographicTransferFunction;
  try
  {
    auto feature = itk::PhotographicFeatureImageFilter<RGBImage, FloatImage>::New();
    feature->SetInput(reader->GetOutput());
    auto window = itk::IntensityWindowingImageFilter<FloatImage, ByteImage>::New();
    window->SetInput(feature->GetOutput());
    window->SetWindowMinimum(0.0f);
    window->SetOutputMinimum(0);
    window->SetOutputMaximum(255);
    for (const TF tf : { TF::L, TF::U, TF::V, TF::RGBGradient, TF::LuvGradient, TF::LuvDot18 })
    {
      feature->SetTransferFunction(tf);
      window->SetWindowMaximum(static_cast<float>(P::DisplayWindow(tf)));
      const std::string path = outdir + "/" + P::FeatureName(tf) + ".png";
      itk::WriteImageFileAtomically(window->GetOutput(), path);
      std::cout << path << "  " << P::Name(tf) << " (" << P::Figure(tf) << "), display window [0, "
                << P::DisplayWindow(tf) << "]\n";
      if (tf == TF::LuvGradient)
      {
        itk::WriteImageFileAtomically(feature->GetOutput(), outdir + "/" + P::FeatureName(tf) + ".mha");
        std::cout << outdir << "/" << P::FeatureName(tf) << ".mha  the same, float dE*uv\n";
      }
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "ColorVolumeSliceExample: " << e.GetDescription() << "\n";
    return 1;
  }
  return 0;
}
