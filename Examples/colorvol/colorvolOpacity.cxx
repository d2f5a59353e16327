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

#include <memory>

namespace colorvol
{
const char * const OpacityHelp = R"(usage: colorvol opacity IN -o OUT.mha [options]

  --tf NAME --scale S --exponent E   as for render
  --gradient G.mha                   also write the color distance gradient (Vector<float, 3>)
  --mask M.mha                       also write the specimen mask (SpecimenMaskImageFilter: 1 on
                                     the specimen, 0 elsewhere) for segmentation work
  --quiet                            no progress bar (one bar on standard error over reading,
                                     opacity and writing, with the time left)
)";

int
Opacity(int argc, char * argv[])
{
  Arguments a;
  if (!ParseInputCommand(argc,
                         argv,
                         { "--tf", "--scale", "--exponent", "--gradient", "--mask" },
                         { "--quiet" },
                         std::string(OpacityHelp) + InputHelp,
                         a))
  {
    return 0;
  }
  const std::string out = OutputPath(a, a.positional[0]);
  // Checked before any work (an unknown name is ReadOpacitySettings' message).
  TransferFunctionEnum tf;
  if (a.Has("--gradient") && itk::PhotographicTransferFunction::FromName(a.Get("--tf", "luv-grad"), tf) &&
      !itk::PhotographicTransferFunction::UsesGradient(tf))
  {
    throw UsageError("--gradient needs a gradient transfer function (rgb-*, luv-*), not --tf " + Name(tf));
  }
  CheckSpecimenOptions(a);
  CheckVolumeOutput(out);
  if (a.Has("--gradient"))
  {
    CheckVolumeOutput(OptionOutputPath(a, "--gradient", a.positional[0]));
  }
  std::unique_ptr<JobProgress> job;
  if (!a.Has("--quiet"))
  {
    job = std::make_unique<JobProgress>(
      "colorvol opacity",
      std::vector<JobProgress::Phase>{ { "reading", 1.0 }, { "opacity", 3.0 }, { "writing", 1.0 } });
  }
  OpacitySettings settings;
  const auto image = ReadInputWithRegion(a, &settings);
  GradientImage::Pointer gradient;
  FloatImage::Pointer opacity;
  try
  {
    ReportMedium(a, settings);
    opacity = ComputeOpacity(image, settings, a.Has("--gradient") ? &gradient : nullptr);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  if (job)
  {
    job->Report(2, 0.0);
  }
  Write(opacity.GetPointer(), out);
  WriteSpecimenMask(a, image, settings);
  if (job)
  {
    job->Finish();
    job.reset();
  }
  std::cout << out << "\n";
  if (a.Has("--gradient"))
  {
    const std::string path = OptionOutputPath(a, "--gradient", a.positional[0]);
    Write(gradient.GetPointer(), path);
    std::cout << path << "\n";
  }
  return 0;
}

} // namespace colorvol
