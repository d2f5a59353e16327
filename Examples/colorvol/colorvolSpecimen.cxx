/*=========================================================================
 *
 *  colorvol: the embedding medium (--background medium | sample:X,Y,W,H) and the specimen inside
 *  it (--specimen, --mask, --region auto's box).
 *
 *=========================================================================*/
#include "colorvolInput.h"
#include "colorvolOutput.h"

#include "itkEmbeddingMediumCalculator.h"
#include "itkImageFileChecks.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkMaskImageFilter.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkSpecimenMaskImageFilter.h"
#include "itkStreamingImageFilter.h"

#include <algorithm>
#include <sstream>
#include <cmath>
#include <iostream>

namespace colorvol
{
bool
NamesMediumModel(const std::string & text)
{
  return text == "medium" || text.rfind("sample:", 0) == 0;
}

void
FindMediumModel(const Arguments & a, const RGBImage * image, const std::string & background, OpacitySettings & o)
{
  (void)a;
  auto calculator = itk::EmbeddingMediumCalculator<RGBImage>::New();
  calculator->SetImage(image);
  if (background != "medium")
  {
    const auto v = Numbers("--background sample:", background.substr(7), 4);
    if (!(v[0] >= 0 && v[1] >= 0 && v[2] >= 1 && v[3] >= 1))
    {
      throw UsageError("--background sample:X,Y,W,H expects X, Y >= 0 and W, H >= 1, got '" + background + "'");
    }
    const auto & largest = image->GetLargestPossibleRegion();
    if (v[0] + v[2] > double(largest.GetSize(0)) || v[1] + v[3] > double(largest.GetSize(1)))
    {
      throw Failure("--background " + background.substr(0, 7) + " box " + background.substr(7) +
                    " is not inside the slices (" + std::to_string(largest.GetSize(0)) + " x " +
                    std::to_string(largest.GetSize(1)) + ")");
    }
    itk::ImageRegion<2> box;
    box.SetIndex(
      { { largest.GetIndex(0) + itk::IndexValueType(v[0]), largest.GetIndex(1) + itk::IndexValueType(v[1]) } });
    box.SetSize({ { itk::SizeValueType(v[2]), itk::SizeValueType(v[3]) } });
    calculator->SetSampleRegion(box);
  }
  calculator->Compute();
  o.mediumFinding = "colorvol: --background " + background + ": " + calculator->GetFinding();
  if (calculator->GetModel().Found())
  {
    o.medium = std::make_shared<const itk::EmbeddingMediumModel>(calculator->GetModel());
  }
  else
  {
    o.suppressBackground = false; // no medium: nothing is suppressed
  }
}

MaskImage::Pointer
ComputeSpecimenMask(const RGBImage * image, const OpacitySettings & o)
{
  auto filter = itk::SpecimenMaskImageFilter<RGBImage, MaskImage>::New();
  filter->SetInput(image);
  filter->SetMediumModel(o.medium);
  auto streamer = itk::StreamingImageFilter<MaskImage, MaskImage>::New();
  streamer->SetInput(filter->GetOutput());
  // A pipeline's input (its information updated) is generated slab by slab (slabs of at most 256
  // MiB of RGB).
  const double bytes = 3.0 * double(image->GetLargestPossibleRegion().GetNumberOfPixels());
  streamer->SetNumberOfStreamDivisions(
    image->GetSource() ? static_cast<unsigned int>(std::max(1.0, std::ceil(bytes / double(256u << 20)))) : 1u);
  try
  {
    streamer->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  MaskImage::Pointer mask = streamer->GetOutput();
  mask->DisconnectPipeline();
  return mask;
}

void
AddSpecimenMask(const Arguments & a,
                const RGBImage * image,
                bool forTheBox,
                itk::SizeValueType maskBudget,
                OpacitySettings & o)
{
  const std::string specimen = a.Get("--specimen", "auto");
  // auto: the mask is held whole (1 byte per voxel), so a volume streamed brick by brick gets it
  // only when it takes at most an eighth of the memory budget.
  const double maskBytes = double(image->GetLargestPossibleRegion().GetNumberOfPixels());
  const bool fits = !image->GetSource() || maskBudget == 0 || maskBytes <= double(maskBudget) / 8.0;
  const auto size = [](double bytes) {
    std::ostringstream os;
    os.setf(std::ios::fixed);
    os.precision(1);
    if (bytes >= double(1u << 30))
    {
      os << bytes / double(1u << 30) << " GiB";
    }
    else
    {
      os << bytes / double(1u << 20) << " MiB";
    }
    return os.str();
  };
  if (o.medium && specimen == "auto" && !fits && !forTheBox)
  {
    o.mediumFinding += "; no specimen mask: it would hold " + size(maskBytes) +
                       " of a volume read brick by brick, more than an eighth of the memory budget (--specimen on "
                       "computes it first)";
  }
  if (o.medium && specimen == "on" && image->GetSource() && maskBudget > 0 && maskBytes > 0.5 * double(maskBudget))
  {
    throw Failure("--specimen on: the specimen mask (" + size(maskBytes) +
                  ", 1 byte per voxel) does not fit half of the memory budget (" + size(double(maskBudget)) +
                  "); raise --memory-budget or use --specimen off");
  }
  if (o.medium && (specimen == "on" || (specimen == "auto" && fits) || forTheBox))
  {
    o.specimen = ComputeSpecimenMask(image, o);
    const size_t n = o.specimen->GetBufferedRegion().GetNumberOfPixels();
    const size_t inside = size_t(std::count_if(
      o.specimen->GetBufferPointer(), o.specimen->GetBufferPointer() + n, [](unsigned char v) { return v != 0; }));
    std::ostringstream line;
    line.setf(std::ios::fixed);
    line.precision(1);
    line << "; the specimen " << 100.0 * double(inside) / double(std::max<size_t>(n, 1)) << "% of the voxels";
    o.mediumFinding += line.str();
  }
}

RGBImage::RegionType
SpecimenBox(const MaskImage * mask, const RGBImage::RegionType & whole)
{
  if (!mask)
  {
    return whole;
  }
  itk::Index<3> lo = whole.GetUpperIndex(), hi = whole.GetIndex();
  bool any = false;
  for (itk::ImageRegionConstIteratorWithIndex<MaskImage> it(mask, mask->GetBufferedRegion()); !it.IsAtEnd(); ++it)
  {
    if (it.Get())
    {
      any = true;
      for (unsigned int k = 0; k < 3; ++k)
      {
        lo[k] = std::min(lo[k], it.GetIndex()[k]);
        hi[k] = std::max(hi[k], it.GetIndex()[k]);
      }
    }
  }
  if (!any)
  {
    return whole;
  }
  RGBImage::RegionType box;
  for (unsigned int k = 0; k < 3; ++k)
  {
    const itk::IndexValueType first = std::max(whole.GetIndex(k), lo[k] - 3);
    const itk::IndexValueType last = std::min(whole.GetUpperIndex()[k], hi[k] + 3);
    box.SetIndex(k, first);
    box.SetSize(k, static_cast<itk::SizeValueType>(last - first + 1));
  }
  return box;
}

MaskImage::Pointer
ExtractMask(const MaskImage * mask, const RGBImage::RegionType & region)
{
  if (!mask)
  {
    return nullptr;
  }
  auto roi = itk::RegionOfInterestImageFilter<MaskImage, MaskImage>::New();
  roi->SetInput(mask);
  roi->SetRegionOfInterest(region);
  roi->Update();
  MaskImage::Pointer out = roi->GetOutput();
  out->DisconnectPipeline();
  return out;
}

void
ReportMedium(const Arguments & a, const OpacitySettings & settings)
{
  if (settings.mediumFinding.empty() || a.Has("--quiet"))
  {
    return;
  }
  if (JobProgress * job = JobProgress::Current())
  {
    job->Note(settings.mediumFinding);
  }
  else
  {
    std::cerr << settings.mediumFinding << "\n";
  }
}

itk::ImageSource<FloatImage>::Pointer
MaskedOpacity(itk::ImageSource<FloatImage> * opacity, const OpacitySettings & settings)
{
  if (!settings.specimen)
  {
    return opacity;
  }
  auto masked = itk::MaskImageFilter<FloatImage, MaskImage, FloatImage>::New();
  masked->SetInput(opacity->GetOutput());
  masked->SetMaskImage(settings.specimen);
  return masked.GetPointer();
}

void
CheckSpecimenOptions(const Arguments & a)
{
  const std::string specimen = a.Get("--specimen", "auto");
  if (specimen != "auto" && specimen != "on" && specimen != "off")
  {
    throw UsageError("--specimen expects auto, on or off, got '" + specimen + "'");
  }
  if (!a.Has("--mask"))
  {
    return;
  }
  if (!NamesMediumModel(a.Get("--background", "medium")))
  {
    throw UsageError("--mask needs --background medium or sample:X,Y,W,H (the specimen lies in a medium), not "
                     "--background " +
                     a.Get("--background"));
  }
  CheckVolumeOutput(OptionOutputPath(a, "--mask", a.positional[0]));
}

void
WriteSpecimenMask(const Arguments & a, const RGBImage * image, const OpacitySettings & settings)
{
  if (!a.Has("--mask"))
  {
    return;
  }
  MaskImage::Pointer mask = settings.specimen;
  if (!mask)
  {
    // --specimen off (or auto without room for it): the mask still; no medium: all specimen.
    if (settings.medium)
    {
      mask = ComputeSpecimenMask(image, settings);
    }
    else
    {
      mask = MaskImage::New();
      mask->CopyInformation(image);
      mask->SetRegions(image->GetLargestPossibleRegion());
      mask->Allocate();
      mask->FillBuffer(1);
    }
  }
  Write(mask.GetPointer(), OptionOutputPath(a, "--mask", a.positional[0]));
}
} // namespace colorvol
