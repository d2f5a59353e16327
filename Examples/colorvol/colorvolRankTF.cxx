/*=========================================================================
 *
 *  colorvol rank-tf: score every transfer function against the boundaries of a label image.
 *
 *=========================================================================*/
#include "colorvolCommands.h"
#include "colorvolInput.h"
#include "colorvolOutput.h"

#include "itkBoundaryScoreCalculator.h"
#include "itkImageFileReader.h"
#include "itkLabelBoundaryImageFilter.h"
#include "itkPhotographicPhantomImageSource.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <sys/stat.h>

namespace colorvol
{
const char * const RankHelp = R"(usage: colorvol rank-tf [IN --labels L.mha] [options]

Scores every transfer function (eq. 13 with its default scale, exponent 1, no background
suppression) against the boundaries of a label image: a voxel is a boundary voxel when one of its
6 face neighbours has another label. For each function: the boundary precision, recall and F1 of
the thresholded opacity at the threshold (of 100) with the best F1, and the opacity contrast
(mean on boundary voxels minus mean elsewhere). Without IN, the photographic phantom and its labels.

  --labels L.mha           the label image on IN's grid
  --size X,Y,Z             phantom size (default 96,96,24)
  --csv FILE               also write the table as CSV
)";

namespace
{
using LabelImage = itk::Image<unsigned char, 3>;

/** The phantom (--size) and its labels. */
void
MakePhantom(const Arguments & a, RGBImage::Pointer & image, LabelImage::Pointer & labels)
{
  auto source = itk::PhotographicPhantomImageSource<RGBImage>::New();
  const auto size = Numbers("--size", a.Get("--size", "96,96,24"), 3);
  for (const double v : size)
  {
    if (!(v >= 3 && v <= 1024 && v == std::floor(v)))
    {
      throw UsageError("--size expects three whole numbers in 3..1024, got '" + a.Get("--size") + "'");
    }
  }
  CheckVoxelBudget(size[0] * size[1] * size[2], "--size " + a.Get("--size", "96,96,24"));
  source->SetSize({ { itk::SizeValueType(size[0]), itk::SizeValueType(size[1]), itk::SizeValueType(size[2]) } });
  source->Update();
  image = source->GetOutput();
  labels = source->GetLabelOutput();
}

/** IN and --labels L on its grid. */
void
ReadLabelledVolume(const Arguments & a, RGBImage::Pointer & image, LabelImage::Pointer & labels)
{
  if (a.positional.size() != 1 || !a.Has("--labels"))
  {
    throw UsageError("expects IN --labels L.mha, or nothing for the phantom");
  }
  image = ReadInput(a.positional[0], ReadInputOptions(a));
  const std::string labelPath = a.Get("--labels");
  struct stat st;
  if (!(::stat(labelPath.c_str(), &st) == 0 && S_ISREG(st.st_mode)))
  {
    throw Failure("--labels '" + labelPath + "' does not exist or is not a regular file");
  }
  try
  {
    itk::ImageFileChecks::ReadHeader(labelPath);
    auto reader = itk::ImageFileReader<LabelImage>::New();
    reader->SetFileName(labelPath);
    reader->SetImageIO(itk::ImageFileChecks::CreateReadIO(labelPath));
    reader->Update();
    labels = reader->GetOutput();
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string d = itk::ImageFileChecks::OneLine(e);
    throw Failure(itk::ImageFileChecks::IsCheckFailure(e) ? d : "cannot read --labels '" + labelPath + "': " + d);
  }
  if (labels->GetLargestPossibleRegion().GetSize() != image->GetLargestPossibleRegion().GetSize())
  {
    std::ostringstream os;
    os << "--labels size " << labels->GetLargestPossibleRegion().GetSize() << " differs from the input's "
       << image->GetLargestPossibleRegion().GetSize();
    throw Failure(os.str());
  }
}

struct Row
{
  std::string tf;
  double precision, recall, f1, threshold, contrast;
};

/** Every transfer function's score (eq. 13 with its default scale, no background suppression). */
std::vector<Row>
Score(const RGBImage * image, const LabelImage * labels)
{
  auto boundary = itk::LabelBoundaryImageFilter<LabelImage>::New();
  boundary->SetInput(labels);
  boundary->Update();
  std::vector<Row> rows;
  for (const TransferFunctionEnum tf : itk::PhotographicTransferFunction::All())
  {
    OpacitySettings o;
    o.tf = tf;
    o.scale = itk::PhotographicTransferFunction::DefaultScale(tf);
    o.suppressBackground = false;
    auto score = itk::BoundaryScoreCalculator<FloatImage, LabelImage>::New();
    score->SetOpacityImage(ComputeOpacity(image, o));
    score->SetBoundaryImage(boundary->GetOutput());
    score->Compute();
    rows.push_back({ Name(tf),
                     score->GetPrecision(),
                     score->GetRecall(),
                     score->GetF1(),
                     score->GetThreshold(),
                     score->GetContrast() });
  }
  std::sort(rows.begin(), rows.end(), [](const Row & x, const Row & y) { return x.f1 > y.f1; });
  return rows;
}
} // namespace

int
RankTF(int argc, char * argv[])
{
  const Arguments a = Parse(argc, argv, 2, { "--labels", "--size", "--csv", "--spacing", "--direction" }, { "--help" });
  if (a.Has("--help"))
  {
    std::cout << RankHelp;
    return 0;
  }
  RGBImage::Pointer image;
  LabelImage::Pointer labels;
  if (a.positional.empty())
  {
    MakePhantom(a, image, labels);
  }
  else
  {
    ReadLabelledVolume(a, image, labels);
  }
  std::vector<Row> rows;
  try
  {
    rows = Score(image, labels);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  std::ostringstream table, csv;
  table << "transfer function  precision  recall     F1  threshold  contrast\n";
  csv << "transfer_function,precision,recall,f1,threshold,contrast\n";
  for (const auto & r : rows)
  {
    char line[256];
    std::snprintf(line,
                  sizeof(line),
                  "%-17s  %9.3f  %6.3f  %5.3f  %9.2f  %8.3f\n",
                  r.tf.c_str(),
                  r.precision,
                  r.recall,
                  r.f1,
                  r.threshold,
                  r.contrast);
    table << line;
    csv << r.tf << "," << r.precision << "," << r.recall << "," << r.f1 << "," << r.threshold << "," << r.contrast
        << "\n";
  }
  std::cout << table.str();
  if (a.Has("--csv"))
  {
    const std::string path = OptionOutputPath(a, "--csv", a.positional.empty() ? "" : a.positional[0]);
    try
    {
      itk::WriteTextFileAtomically(csv.str(), path);
    }
    catch (const itk::ExceptionObject &)
    {
      throw Failure("cannot write --csv '" + path + "'");
    }
  }
  return 0;
}
} // namespace colorvol
