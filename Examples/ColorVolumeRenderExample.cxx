/*=========================================================================
 *
 *  ColorVolumeRenderExample: volume renderings of the Visible Human head stack (paper Fig. 10/11
 *  style): L*u*v* gradient magnitude (eq. 15) and eq. 18 opacity, side and top views, with and
 *  without a cut-away, ray-cast with the photograph's own colors.
 *
 *  Usage: ColorVolumeRenderExample VHP_HEAD_FOLDER|--phantom OUTDIR [SIZE]
 *  (--phantom renders a small built-in stand-in volume, for machines without the shared data.)
 *  Exit codes: 0 ok, 1 failure, 2 usage.
 *
 *=========================================================================*/
#include "ColorVolumeIO.h"
#include "ColorVolumeRendering.h"

#include "itkImageFileWriter.h"

#include <cstdio>
#include <iostream>
#include <string>
#include <sys/stat.h>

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
    namespace R = ColorVolumeRendering;
    const bool phantom = folder == "--phantom";
    auto stack = phantom ? R::MakeBuiltInPhantom() : R::ReadHeadStack(folder);
    const auto background = phantom ? R::PhantomBackground() : R::White();
    auto head = R::Extract(stack, R::ForegroundRegion(stack, background));
    for (const auto kind : { R::OpacityKind::LuvGradientMagnitude, R::OpacityKind::LuvDotEq18 })
    {
      const auto opacity = R::Opacity(head, kind, 1.0 / 40.0, 1.0, background);
      for (const bool top : { false, true })
      {
        for (const bool cut : { false, true })
        {
          const std::string name =
            std::string("head_") + R::Name(kind) + (top ? "_top" : "_side") + (cut ? "_cut" : "");
          const std::string path = outdir + "/" + name + ".png";
          ColorVolumeIO::WriteAtomically(R::Render(head, opacity, top, cut, size).GetPointer(), path);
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
  catch (const std::exception & e)
  {
    std::cerr << "ColorVolumeRenderExample: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
