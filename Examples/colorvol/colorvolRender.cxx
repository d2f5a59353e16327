/*=========================================================================
 *
 *  colorvol render: ray-cast a volume with an opacity transfer function.
 *
 *=========================================================================*/
#include "colorvolCommands.h"
#include "colorvolInput.h"
#include "colorvolOutput.h"
#include "colorvolRenderOptions.h"

#include "itkColorVolumeRayCastImageFilter.h"
#include "itkImageFileChecks.h"
#include "itkRGBAPixel.h"
#include "itkSliceStackFileNames.h"

#include <cmath>
#include <iostream>
#include <sstream>
#include <map>

#include <memory>
#include <sys/stat.h>

namespace colorvol
{
namespace
{
/** A file that cannot stream (compressed, or a format read whole) must fit the budget whole: its
 * RGB and the opacity computed from it (4 bytes per voxel) at the least. */
void
CheckWholeReadFits(const std::string & in, itk::SizeValueType budget)
{
  struct stat st;
  if (in.rfind("phantom:", 0) == 0 || itk::SliceStackFileNames::IsStack(in) || ::stat(in.c_str(), &st) != 0 ||
      !S_ISREG(st.st_mode))
  {
    return; // not a file: ReadInput says what it is
  }
  itk::ImageIOBase::Pointer io;
  try
  {
    io = itk::ImageFileChecks::ReadHeader(in);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  double voxels = 1.0;
  for (unsigned int d = 0; d < io->GetNumberOfDimensions(); ++d)
  {
    voxels *= double(io->GetDimensions(d));
  }
  const double bytes = voxels * (3.0 + 4.0);
  if (bytes > double(budget))
  {
    std::ostringstream os;
    os.precision(3);
    os << "'" << in
       << "' cannot be read region by region (only uncompressed MetaImage and raw NRRD stream) and read whole "
       << "its " << voxels * 1e-6 << " Mvoxel need " << bytes / double(1 << 30) << " GiB, more than --memory-budget "
       << double(budget) / double(1 << 30)
       << " GiB; write it as uncompressed .mha or .nrrd to render it brick by brick";
    throw Failure(os.str());
  }
}

} // namespace

const char * const RenderHelp = R"(usage: colorvol render IN -o OUT.png [options]

  --tf NAME                L, u, v, rgb-grad, luv-grad, rgb-dot16|17|18, luv-dot16|17|18
                           (default luv-grad)
  --scale S --exponent E   eq. 13: opacity = clamp((alpha * S)^E); default scale per --tf, E = 1
  --view V                 left, right, anterior, posterior, superior, inferior or X,Y,Z
  --up X,Y,Z               view-up (default: superior, or anterior for superior/inferior views)
  --size N | WxH           output size (default 512)
  --zoom Z                 default 1 (the whole volume fits)
  --perspective            perspective projection (default orthographic)
  --sample-distance MM     default: the smallest spacing
  --shading on|off         ambient + diffuse shading (default on)
  --shadows on|off         shadows (default off)
  --oblique-parts on|off   rays off the axes sampled at the middles of eight parts of each
                           segment (default on), or at the segments' middles (off: 2.5-4x
                           faster, several times the error)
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
  auto caster = RenderCaster::New();
  SetBricking(a, caster.GetPointer());
  // A generated input stays a pipeline: the caster pulls the regions it needs through the opacity
  // filter (whole, or brick by brick); a read one is in memory.
  std::unique_ptr<JobProgress> job;
  if (!a.Has("--quiet"))
  {
    job = std::make_unique<JobProgress>("colorvol render",
                                        std::vector<JobProgress::Phase>{ { "reading", 1.0 }, { "rendering", 9.0 } });
  }
  const itk::SizeValueType budget =
    caster->GetMemoryBudget() > 0 ? caster->GetMemoryBudget() : RenderCaster::DefaultMemoryBudget();
  const StreamedInput streamed = StreamInput(a, budget);
  RGBImage::Pointer image = streamed.image;
  OpacitySettings settings;
  try
  {
    if (image)
    {
      settings = ReadOpacitySettings(a, image, false, budget);
    }
    else
    {
      CheckWholeReadFits(a.positional[0], budget);
      image = ReadInputWithRegion(a, &settings);
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  // A stack's decoded slices and the specimen mask share the budget.
  const itk::SizeValueType held =
    streamed.sliceCacheBytes + (settings.specimen ? settings.specimen->GetBufferedRegion().GetNumberOfPixels() : 0);
  caster->SetMemoryBudget(budget > held ? budget - held : 1);
  const auto opacity = MakeOpacityFilter(image, settings);
  const auto masked = MaskedOpacity(opacity, settings);

  caster->SetColorImage(image);
  SetCamera(a, caster.GetPointer());
  SetCutAways(a, caster.GetPointer());
  itk::FixedArray<double, 4> background;
  background.Fill(0.0);
  caster->SetBackground(background);
  caster->SetOpacityImage(masked->GetOutput());
  try
  {
    if (job)
    {
      // In bricks the caster computes the opacity brick by brick as its rays reach them, and its
      // progress covers both; whole, the opacity is computed first.
      caster->UpdateOutputInformation();
      if (caster->GetBrickSizeUsed() > 0)
      {
        job->ReplacePhases(streamed.image ? 0 : 1,
                           { { "opacity and rendering, brick by brick", 9.0 }, { "writing", 0.3 } });
        job->Observe(caster.GetPointer(), "opacity and rendering, brick by brick");
      }
      else
      {
        job->ReplacePhases(streamed.image ? 0 : 1, { { "opacity", 4.0 }, { "rendering", 5.0 }, { "writing", 0.3 } });
        job->Observe(opacity.GetPointer(), "opacity");
        job->Observe(caster.GetPointer(), "rendering");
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
