/*=========================================================================
 *
 *  colorvol opacity: write the opacity volume (and the color distance gradient) for
 *  segmentation work.
 *
 *=========================================================================*/
#include "colorvolCommands.h"
#include "colorvolInput.h"
#include "colorvolOutput.h"

#include <iostream>

namespace colorvol
{
const char * const OpacityHelp = R"(usage: colorvol opacity IN -o OUT.mha [options]

  --tf NAME --scale S --exponent E   as for render
  --gradient G.mha                   also write the color distance gradient (Vector<float, 3>)
)";

int
Opacity(int argc, char * argv[])
{
  Arguments a;
  if (!ParseInputCommand(
        argc, argv, { "--tf", "--scale", "--exponent", "--gradient" }, {}, std::string(OpacityHelp) + InputHelp, a))
  {
    return 0;
  }
  const std::string out = OutputPath(a, a.positional[0]);
  const auto image = ReadInputWithRegion(a);
  const auto settings = ReadOpacitySettings(a, image);
  GradientImage::Pointer gradient;
  FloatImage::Pointer opacity;
  try
  {
    opacity = ComputeOpacity(image, settings, a.Has("--gradient") ? &gradient : nullptr);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  Write(opacity.GetPointer(), out);
  std::cout << out << "\n";
  if (a.Has("--gradient"))
  {
    if (!gradient)
    {
      throw UsageError("--gradient needs a gradient transfer function (rgb-*, luv-*), not --tf " + Name(settings.tf));
    }
    const std::string path = OptionOutputPath(a, "--gradient", a.positional[0]);
    Write(gradient.GetPointer(), path);
    std::cout << path << "\n";
  }
  return 0;
}

} // namespace colorvol
