/*=========================================================================
 *
 *  colorvol: the pipeline of colorvol render, set up once and set again.
 *
 *=========================================================================*/
#include "colorvolRenderJob.h"

#include "itkImageFileChecks.h"
#include "itkSliceStackFileNames.h"

#include <sstream>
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

/** The options that decide the medium model and the specimen mask. */
std::string
MediumKey(const Arguments & a)
{
  return a.Get("--background", "medium") + '\n' + a.Get("--specimen", "auto");
}
} // namespace

std::string
RenderJob::OpacityKey(const Arguments & a)
{
  std::string key;
  for (const char * name : { "--tf", "--scale", "--exponent", "--background", "--background-tolerance", "--specimen" })
  {
    key += std::string(name) + '=' + (a.Has(name) ? a.Get(name) : std::string("\x01")) + '\n';
  }
  return key;
}

RenderJob::RenderJob(const Arguments & a) : m_Caster(RenderCaster::New())
{
  SetBricking(a, m_Caster.GetPointer());
  m_Budget = m_Caster->GetMemoryBudget() > 0 ? m_Caster->GetMemoryBudget() : RenderCaster::DefaultMemoryBudget();
  m_Input = StreamInput(a, m_Budget);
  m_Image = m_Input.image;
  m_Streamed = m_Image.IsNotNull();
  m_RegionAuto = a.Get("--region") == "auto";
  OpacitySettings settings;
  try
  {
    if (m_Streamed)
    {
      settings = ReadOpacitySettings(a, m_Image, false, m_Budget);
    }
    else
    {
      CheckWholeReadFits(a.positional[0], m_Budget);
      m_Image = ReadInputWithRegion(a, &settings);
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  m_Caster->SetColorImage(m_Image);
  itk::FixedArray<double, 4> background;
  background.Fill(0.0);
  m_Caster->SetBackground(background);
  m_OpacityKey = OpacityKey(a);
  m_MediumKey = m_FirstMediumKey = MediumKey(a);
  m_FirstSettings = settings;
  this->UseSettings(settings);
}

bool
RenderJob::SetOpacityOptions(const Arguments & a)
{
  const std::string key = OpacityKey(a);
  if (key == m_OpacityKey)
  {
    return false;
  }
  // The medium model and specimen mask of the current or the first options are reused.
  const std::string mediumKey = MediumKey(a);
  const OpacitySettings * sameMedium = mediumKey == m_MediumKey        ? &m_Settings
                                       : mediumKey == m_FirstMediumKey ? &m_FirstSettings
                                                                       : nullptr;
  if (!sameMedium && m_RegionAuto && NamesMediumModel(a.Get("--background", "medium")))
  {
    // The box of --region auto is the specimen's in the first medium: another medium would make
    // another box, another volume.
    throw Failure("with --region auto the --background medium model stays the one the volume was cropped with ('" +
                  m_FirstMediumKey.substr(0, m_FirstMediumKey.find('\n')) + "')");
  }
  OpacitySettings settings;
  try
  {
    settings = ReadOpacitySettings(a, m_Image, false, m_Streamed ? m_Budget : 0, sameMedium);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  m_OpacityKey = key;
  m_MediumKey = mediumKey;
  this->UseSettings(settings);
  return true;
}

void
RenderJob::UseSettings(const OpacitySettings & settings)
{
  m_Settings = settings;
  // A stack's decoded slices and the specimen mask share the budget.
  const itk::SizeValueType held =
    m_Input.sliceCacheBytes + (settings.specimen ? settings.specimen->GetBufferedRegion().GetNumberOfPixels() : 0);
  m_Caster->SetMemoryBudget(m_Budget > held ? m_Budget - held : 1);
  m_Opacity = MakeOpacityFilter(m_Image, settings);
  m_Masked = MaskedOpacity(m_Opacity, settings);
  m_Caster->SetOpacityImage(m_Masked->GetOutput());
}

void
RenderJob::SetView(const Arguments & a)
{
  SetCamera(a, m_Caster.GetPointer());
  SetCutAways(a, m_Caster.GetPointer());
}
} // namespace colorvol
