/*=========================================================================
 *
 *  ColorVolumeSliceExample: the paper's Fig. 2, 6 and 8 on one photographic slice.
 *
 *  Reads an RGB slice (any format ITK reads) and writes into OUTDIR the L*, u*, v* component
 *  opacities, the RGB and L*u*v* color distance gradient magnitudes (eq. 14, 15) and the L*u*v*
 *  gradient dot product opacity (eq. 18), each as an 8-bit PNG through its fixed window, plus the
 *  float L*u*v* gradient magnitude as MetaImage.
 *
 *  Usage: ColorVolumeSliceExample INPUT OUTDIR
 *  Exit codes: 0 ok, 1 failure (unreadable input, unwritable output), 2 usage.
 *
 *=========================================================================*/
#include "ColorVolumeFeatures.h"
#include "ColorVolumeIO.h"

#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"

#include <cstdio>
#include <iostream>
#include <string>
#include <sys/stat.h>

namespace
{
using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 2>;
using ColorVolumeIO::WriteAtomically;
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

  RGBImage::Pointer rgb;
  try
  {
    auto reader = itk::ImageFileReader<RGBImage>::New();
    reader->SetFileName(input);
    reader->Update();
    rgb = reader->GetOutput();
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

  try
  {
    const auto features = ColorVolumeFeatures::Compute<2>(rgb);
    for (const auto & f : features)
    {
      const std::string path = outdir + "/" + f.name + ".png";
      WriteAtomically(ColorVolumeFeatures::Quantize<unsigned char, 2>(f).GetPointer(), path);
      std::cout << path << "  " << f.description << ", display window [0, " << f.windowMaximum << "]\n";
      if (f.name == "luv_gradient_magnitude")
      {
        WriteAtomically(f.image.GetPointer(), outdir + "/" + f.name + ".mha");
        std::cout << outdir << "/" << f.name << ".mha  the same, float dE*uv\n";
      }
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "ColorVolumeSliceExample: " << e.GetDescription() << "\n";
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << "ColorVolumeSliceExample: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
