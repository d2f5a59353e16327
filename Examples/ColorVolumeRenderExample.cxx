/*=========================================================================
 *
 *  ColorVolumeRenderExample: volume renderings of the Visible Human head stack (paper Fig. 10/11
 *  style): L*u*v* gradient magnitude (eq. 15) and eq. 18 opacity, side and top views, with and
 *  without a cut-away, ray-cast with the photograph's own colors. An ITK pipeline of the
 *  toolkit's classes, from the slices to the PNGs.
 *
 *  Usage: ColorVolumeRenderExample VHP_HEAD_FOLDER|--phantom OUTDIR [SIZE]
 *  (--phantom renders a small built-in stand-in volume, for machines without the shared data.)
 *  Exit codes: 0 ok, 1 failure, 2 usage.
 *
 *=========================================================================*/
#include "itkAtomicImageFileWriter.h"
#include "itkStraightAlphaImageFilter.h"
#include "itkColorVolumeRayCastImageFilter.h"
#include "itkForegroundRegionCalculator.h"
#include "itkPhotographicOpacityImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkSliceStackImageReader.h"

#include <iostream>
#include <string>
#include <sys/stat.h>

namespace
{
using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;
using FloatImage = itk::Image<float, 3>;
// The caster's premultiplied float RGBA, and the PNGs' straight 8-bit RGBA (StraightAlphaImageFilter).
using RenderImage = itk::Image<itk::RGBAPixel<float>, 2>;
using PictureImage = itk::Image<itk::RGBAPixel<unsigned char>, 2>;
using TF = itk::PhotographicTransferFunctionEnums::TransferFunction;

/** The vhp-head stack (1020.jpg ... 1160.jpg) in LPS: 1.32 x 1.32 x 5 mm; the photographs look
 * down on the cut surface, columns toward the patient's left, rows toward anterior, slice numbers
 * toward the feet, hence the direction diag(1, -1, -1). */
RGBImage::Pointer
ReadHeadStack(const std::string & folder)
{
  auto reader = itk::SliceStackImageReader<RGBImage>::New();
  reader->SetPattern(folder);
  RGBImage::SpacingType spacing;
  spacing[0] = spacing[1] = 1.32;
  spacing[2] = 5.0;
  reader->SetOutputSpacing(spacing);
  RGBImage::DirectionType lps;
  lps.SetIdentity();
  lps(1, 1) = lps(2, 2) = -1.0;
  reader->SetOutputDirection(lps);
  reader->Update();
  return reader->GetOutput();
}

/** The built-in stand-in: the photographic phantom, head-sized, 1.32 x 1.32 x 5 mm. */
RGBImage::Pointer
MakePhantom()
{
  auto source = itk::PhotographicPhantomImageSource<RGBImage>::New();
  source->SetSize({ { 160, 128, 30 } });
  itk::PhotographicPhantomImageSource<RGBImage>::SpacingType spacing;
  spacing[0] = 1.32;
  spacing[1] = 1.32;
  spacing[2] = 5.0;
  source->SetSpacing(spacing);
  source->Update();
  return source->GetOutput();
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 3 || argc > 4)
  {
    std::cerr << "usage: " << argv[0] << " VHP_HEAD_FOLDER|--phantom OUTDIR [SIZE]\n"
              << "  renders the head stack (1020.jpg ... 1160.jpg) into OUTDIR as SIZE x SIZE PNGs (default 512)\n";
    return 2;
  }
  const std::string folder = argv[1];
  const std::string outdir = argv[2];
  const unsigned int size = argc == 4 ? static_cast<unsigned int>(std::stoul(argv[3])) : 512u;
  struct stat st;
  if (::stat(outdir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
  {
    std::cerr << "ColorVolumeRenderExample: output folder '" << outdir << "' does not exist\n";
    return 1;
  }
  try
  {
    const bool phantom = folder == "--phantom";
    const RGBImage::Pointer stack = phantom ? MakePhantom() : ReadHeadStack(folder);
    // The published stack's background is white, the phantom's the blue medium.
    const auto background = phantom ? itk::PhotographicPhantomImageSource<RGBImage>::MediumColor()
                                    : itk::RGBPixel<unsigned char>(static_cast<unsigned char>(255));
    auto foreground = itk::ForegroundRegionCalculator<RGBImage>::New(); // the head without the frame
    foreground->SetImage(stack);
    foreground->SetBackgroundColor(background);
    foreground->Compute();
    auto head = itk::RegionOfInterestImageFilter<RGBImage, RGBImage>::New();
    head->SetInput(stack);
    head->SetRegionOfInterest(foreground->GetRegion());
    auto opacity = itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>::New();
    opacity->SetInput(head->GetOutput());
    opacity->SetScale(1.0 / 40.0);
    opacity->SuppressBackgroundOn(); // the background becomes transparent
    opacity->SetBackgroundRGB(background);
    auto caster = itk::ColorVolumeRayCastImageFilter<RGBImage, FloatImage, RenderImage>::New();
    caster->SetColorImage(head->GetOutput());
    caster->SetOpacityImage(opacity->GetOutput());
    caster->SetOutputSize({ { size, size } });
    auto straight = itk::StraightAlphaImageFilter<RenderImage, PictureImage>::New();
    straight->SetInput(caster->GetOutput());
    auto writer = itk::AtomicImageFileWriter<PictureImage>::New();
    writer->SetInput(straight->GetOutput());
    for (const TF tf : { TF::LuvGradient, TF::LuvDot18 })
    {
      opacity->SetTransferFunction(tf);
      for (const bool top : { false, true })
      {
        caster->SetView(top ? itk::ColorVolumeRayCastImageFilterEnums::View::Superior
                            : itk::ColorVolumeRayCastImageFilterEnums::View::Left);
        for (const bool cut : { false, true })
        {
          caster->SetCutAway(cut);
          const std::string path = outdir + "/head_" + (tf == TF::LuvGradient ? "luv_gradient" : "luv_dot_eq18") +
                                   (top ? "_top" : "_side") + (cut ? "_cut" : "") + ".png";
          writer->SetFileName(path);
          writer->Update();
          std::cout << path << "\n";
        }
      }
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "ColorVolumeRenderExample: " << e.GetDescription() << "\n";
    return 1;
  }
  return 0;
}
