/*=========================================================================
 *
 *  colorvol: the command-line tool. Render a photographic color volume with any of the paper's
 *  opacity transfer functions, write opacity / gradient volumes for segmentation work, the
 *  paper's figure set, the photographic phantom, a ranking of the transfer functions, or compare
 *  two images channel by channel.
 *
 *  Exit codes: 0 ok, 1 failure (a file, a parameter, what was expected), 2 usage.
 *
 *=========================================================================*/
#include "colorvolCommands.h"
#include "colorvolArguments.h"
#include "colorvolInput.h"

#include "itkImageFileChecks.h"

#include <algorithm>
#include <iostream>
#include <string>

namespace colorvol
{
namespace
{
const char * const MainHelp = R"(colorvol: volume rendering of photographic color volumes (Ebert et al. 2002)

usage: colorvol COMMAND [options]

commands:
  render IN -o OUT.png     ray-cast IN with an opacity transfer function
  opacity IN -o OUT.mha    write the opacity volume (and --gradient G.mha) for segmentation work
  phantom -o OUT.mha       write the photographic phantom (and --labels L.mha)
  figures IN -o DIR        the paper's figure set on IN, with an index.html contact sheet
  rank-tf [IN --labels L]  score every transfer function by how well its opacity delineates the
                           label boundaries (default: on the phantom)
  compare A B              compare two images channel by channel (regression tests)
  view IN                  explore IN in the browser: a local server and its page
  help [COMMAND]           this text, or a command's options

IN is any volume or image ITK reads (MetaImage, NRRD, NIfTI, TIFF, PNG, JPEG, EXR, ...), a folder
of numbered slices, a glob ('slices/*.png') or a printf pattern ('vm%04d.png') of slices, stacked
in numeric order. Exit codes: 0 ok, 1 failure, 2 usage.
)";

} // namespace
} // namespace colorvol

int
ColorvolMain(int argc, char * argv[])
{
  using namespace colorvol;
  // OpenImageIO serves the formats ITK's own IOs lack (OpenEXR, ...) and reads PNG and JPEG.
  itk::ImageFileChecks::PreferOpenImageIOForPNGAndJPEG();
  const std::string command = argc > 1 ? argv[1] : "";
  try
  {
    if (command == "render")
    {
      return Render(argc, argv);
    }
    if (command == "opacity")
    {
      return Opacity(argc, argv);
    }
    if (command == "phantom")
    {
      return Phantom(argc, argv);
    }
    if (command == "figures")
    {
      return Figures(argc, argv);
    }
    if (command == "rank-tf")
    {
      return RankTF(argc, argv);
    }
    if (command == "compare")
    {
      return Compare(argc, argv);
    }
    if (command == "view")
    {
      return View(argc, argv);
    }
    if (command == "help" || command == "--help" || command == "-h")
    {
      const std::string what = argc > 2 ? argv[2] : "";
      std::cout << (what == "render"    ? std::string(RenderHelp) + InputHelp
                    : what == "opacity" ? std::string(OpacityHelp) + InputHelp
                    : what == "phantom" ? std::string(PhantomHelp)
                    : what == "rank-tf" ? std::string(RankHelp)
                    : what == "figures" ? std::string(FiguresHelp) + InputHelp
                    : what == "compare" ? std::string(CompareHelp)
                    : what == "view"    ? std::string(ViewHelp) + InputHelp
                                        : std::string(MainHelp));
      return 0;
    }
    std::cerr << "colorvol: " << (command.empty() ? "no command" : "unknown command '" + command + "'")
              << "; see colorvol --help\n";
    return 2;
  }
  catch (const UsageError & e)
  {
    std::cerr << "colorvol " << command << ": " << e.what() << "; see colorvol " << command << " --help\n";
    return 2;
  }
  catch (const Failure & e)
  {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    std::cerr << "colorvol " << command << ": " << what << "\n";
    return e.exitCode;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "colorvol " << command << ": " << itk::ImageFileChecks::OneLine(e) << "\n";
    return 1;
  }
  catch (const std::exception & e)
  {
    std::cerr << "colorvol " << command << ": " << e.what() << "\n";
    return 1;
  }
}
