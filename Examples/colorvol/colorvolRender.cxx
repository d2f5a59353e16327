/*=========================================================================
 *
 *  colorvol render: ray-cast a volume with an opacity transfer function.
 *
 *=========================================================================*/
#include "colorvolCommands.h"
#include "colorvolInput.h"
#include "colorvolOutput.h"
#include "colorvolRenderJob.h"

#include "itkImageFileChecks.h"

#include <iostream>
#include <memory>

namespace colorvol
{
const char * const RenderHelp = R"(usage: colorvol render IN -o OUT.png [options]

  --tf NAME                L, u, v, rgb-grad, luv-grad, rgb-dot16|17|18, luv-dot16|17|18
                           (default luv-grad)
  --scale S --exponent E   eq. 13: opacity = clamp((alpha * S)^E); default scale per --tf, E = 1
  --view V                 left, right, anterior, posterior, superior, inferior or X,Y,Z
  --up X,Y,Z               view-up (default: superior, or anterior for superior/inferior views)
  --size N | WxH           output size (default 512)
  --zoom Z                 default 1 (the whole volume fits)
  --perspective            perspective projection (default orthographic)
  --view-angle DEG         perspective: the vertical view angle (default 30)
  --camera-distance MM     perspective: the eye's distance from the volume's centre along the view
                           (default 0: just outside the volume's bounding sphere; less puts the
                           eye inside)
  --sample-distance MM     default: the smallest spacing
  --shading on|off         ambient + diffuse shading (default on)
  --shadows on|off         shadows (default off)
  --oblique-parts on|off   rays off the axes sampled at the middles of eight parts of each
                           segment (default on), or at the segments' middles (off: 2.5-4x
                           faster, several times the error)
  --face-pieces MODE       on, off or auto (default: on when a perspective camera's eye lies
                           inside the volume): each part also cut where it crosses a cell's
                           face, about half the error of a view from inside opaque tissue at
                           1.3-1.65x the time
  --crop X0,Y0,Z0,X1,Y1,Z1 render only this index box
  --clip PX,PY,PZ,NX,NY,NZ keep the half-space the normal points into (up to 6)
  --memory-budget SIZE     most memory for the voxel records and a stack's decoded slices (at
                           most half), e.g. 2G, 512M (default: a quarter of the machine's); a
                           larger volume renders brick by brick, reading or generating only the
                           bricks rays reach (phantom:, slice stacks, uncompressed .mha, raw .nrrd)
  --brick-size N           bricks of N^3 voxels, a multiple of 8 (default: whole records when
                           they fit the budget and 512 MiB, about 33 Mvoxel, else 64)
  --mask M.mha             also write the specimen mask (SpecimenMaskImageFilter, 1 inside) of
                           the rendered volume
  --quiet                  no progress bar
)";

int
Render(int argc, char * argv[])
{
  Arguments a;
  if (!ParseInputCommand(argc, argv, RenderOptions, RenderFlags, std::string(RenderHelp) + InputHelp, a))
  {
    return 0;
  }
  const std::string out = OutputPath(a, a.positional[0]);
  CheckSpecimenOptions(a);
  // A generated or streamed input stays a pipeline: the caster pulls the regions it needs
  // through the opacity filter (whole, or brick by brick); a read one is in memory.
  std::unique_ptr<JobProgress> job;
  if (!a.Has("--quiet"))
  {
    job = std::make_unique<JobProgress>("colorvol render",
                                        std::vector<JobProgress::Phase>{ { "reading", 1.0 }, { "rendering", 9.0 } });
  }
  RenderJob render(a);
  render.SetView(a);
  RenderCaster * caster = render.GetCaster();
  const OpacitySettings & settings = render.GetSettings();
  const RGBImage * image = render.GetImage();
  try
  {
    if (job)
    {
      // In bricks the caster computes the opacity brick by brick as its rays reach them, and its
      // progress covers both; whole, the opacity is computed first.
      caster->UpdateOutputInformation();
      if (caster->GetBrickSizeUsed() > 0)
      {
        job->ReplacePhases(render.IsStreamed() ? 0 : 1,
                           { { "opacity and rendering, brick by brick", 9.0 }, { "writing", 0.3 } });
        job->Observe(caster, "opacity and rendering, brick by brick");
      }
      else
      {
        job->ReplacePhases(render.IsStreamed() ? 0 : 1,
                           { { "opacity", 4.0 }, { "rendering", 5.0 }, { "writing", 0.3 } });
        job->Observe(render.GetOpacityFilter(), "opacity");
        job->Observe(caster, "rendering");
      }
    }
    ReportMedium(a, settings);
    caster->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  if (job)
  {
    job->Report(job->GetNumberOfPhases() - 1, 0.0);
  }
  WriteRendering(caster->GetOutput(), out);
  WriteSpecimenMask(a, image, settings);
  if (job)
  {
    job->Finish();
    job.reset();
  }
  std::cout << out << "\n";
  if (!a.Has("--quiet") && caster->GetBrickSizeUsed() > 0)
  {
    const double voxels = double(caster->GetRenderRegion().GetNumberOfPixels());
    std::cerr << "colorvol render: " << caster->GetNumberOfBrickBuilds() << " of " << caster->GetNumberOfBricks()
              << " bricks of " << caster->GetBrickSizeUsed() << "^3 built, records peak "
              << double(caster->GetPeakRecordBytes()) / double(1 << 20) << " MiB ("
              << double(caster->GetPeakRecordBytes()) / voxels << " bytes per voxel)\n";
  }
  return 0;
}

} // namespace colorvol
