/*=========================================================================
 *
 *  colorvol figures: the paper's figure set on one volume, with an index.html contact sheet.
 *
 *=========================================================================*/
#include "colorvolCommands.h"
#include "colorvolInput.h"
#include "colorvolOutput.h"

#include "itkColorVolumeRayCastImageFilter.h"
#include "itkRGBAPixel.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>
#include <sys/stat.h>

namespace colorvol
{
const char * const FiguresHelp = R"(usage: colorvol figures IN -o DIR [options]

Writes the paper's figure set into the folder DIR: on one slice (--slice, default the middle),
Fig. 1 (the photograph), Fig. 2 (L*, u*, v* opacities), Fig. 6 (RGB and L*u*v* gradient
magnitudes), Fig. 7 (those and the eq. 18 opacities composited in yellow-green over the slice) and
Fig. 8 (RGB and L*u*v* dot products, eq. 16-18); and Fig. 9-11-style renderings of the volume
(each component and gradient; u* and the dot products cut away; L*u*v* gradient side and top views
at the paper's exponents 1.2, 0.9, 0.5 and 1.0). index.html names each image's transfer function
and parameters.

  --slice N                the slice index (z) of the slice figures
  --size N                 rendering size (default 256)
)";

namespace
{
using RenderImage = itk::Image<itk::RGBAPixel<float>, 2>; // premultiplied; written straight (WriteRendering)

/** One file of the set, and what the contact sheet says of it. */
struct Entry
{
  std::string file, figure, what;
};

/** One slice of a volume as a one-slice volume (the 3-D filters then treat it as the paper's 2-D
 * slice: the dot products have no neighbours across it, the gradient's z component is 0). */
RGBImage::Pointer
OneSlice(const RGBImage * image, long z)
{
  auto region = image->GetLargestPossibleRegion();
  region.SetIndex(2, region.GetIndex(2) + z);
  region.SetSize(2, 1);
  return Extract(image, region);
}

/** A one-slice volume's pixels as a 2-D image. */
template <typename TPixel>
typename itk::Image<TPixel, 2>::Pointer
Flatten(const itk::Image<TPixel, 3> * image)
{
  using Out = itk::Image<TPixel, 2>;
  auto out = Out::New();
  out->SetRegions(typename Out::SizeType{
    { image->GetLargestPossibleRegion().GetSize(0), image->GetLargestPossibleRegion().GetSize(1) } });
  out->Allocate();
  std::copy(image->GetBufferPointer(),
            image->GetBufferPointer() + out->GetBufferedRegion().GetNumberOfPixels(),
            out->GetBufferPointer());
  return out;
}

/** A rendering of the paper's Fig. 9-11: from the patient's left or the top, optionally cut away
 * through the middle, headlight shading, transparent background. */
RenderImage::Pointer
RenderShot(const RGBImage * rgb, const FloatImage * opacity, bool top, bool cutAway, unsigned int size)
{
  using Caster = itk::ColorVolumeRayCastImageFilter<RGBImage, FloatImage, RenderImage>;
  auto caster = Caster::New();
  caster->SetColorImage(rgb);
  caster->SetOpacityImage(opacity);
  caster->SetView(top ? Caster::ViewEnum::Superior : Caster::ViewEnum::Left);
  caster->SetOutputSize({ { size, size } });
  caster->SetCutAway(cutAway);
  caster->Update();
  RenderImage::Pointer out = caster->GetOutput();
  out->DisconnectPipeline();
  return out;
}

/** The paper's figure of each transfer function's slice image. */
std::string
SliceFigure(TransferFunctionEnum tf)
{
  using T = TransferFunctionEnum;
  static const std::map<T, std::string> figures = { { T::L, "Fig. 2b" },
                                                    { T::U, "Fig. 2c" },
                                                    { T::V, "Fig. 2d" },
                                                    { T::RGBGradient, "Fig. 6a" },
                                                    { T::LuvGradient, "Fig. 6b" },
                                                    { T::RGBDot16, "Fig. 8 (eq. 16)" },
                                                    { T::RGBDot17, "Fig. 8 (eq. 17)" },
                                                    { T::RGBDot18, "Fig. 8a" },
                                                    { T::LuvDot16, "Fig. 8 (eq. 16)" },
                                                    { T::LuvDot17, "Fig. 8 (eq. 17)" },
                                                    { T::LuvDot18, "Fig. 8b" } };
  return figures.at(tf);
}

/** Fig. 1, 2, 6, 7 and 8 on one slice. */
void
WriteSliceFigures(const RGBImage * slice,
                  const OpacitySettings & options,
                  const std::string & dir,
                  long z,
                  std::vector<Entry> & entries)
{
  const auto write =
    [&](const auto * img, const std::string & file, const std::string & figure, const std::string & what) {
      Write(img, dir + "/" + file);
      entries.push_back({ file, figure, what });
      std::cout << dir << "/" << file << "\n";
    };
  write(Flatten(slice).GetPointer(), "fig1_slice.png", "Fig. 1a", "the photograph, slice " + std::to_string(z));
  for (const TransferFunctionEnum tf : itk::PhotographicTransferFunction::All())
  {
    OpacitySettings o = options;
    o.tf = tf;
    o.scale = itk::PhotographicTransferFunction::DefaultScale(tf);
    o.exponent = 1.0;
    const auto opacity = Flatten(ComputeOpacity(slice, o).GetPointer());
    auto gray = itk::Image<unsigned char, 2>::New();
    gray->SetRegions(opacity->GetLargestPossibleRegion());
    gray->Allocate();
    const size_t n = gray->GetBufferedRegion().GetNumberOfPixels();
    for (size_t i = 0; i < n; ++i)
    {
      gray->GetBufferPointer()[i] = static_cast<unsigned char>(std::lround(255.0 * opacity->GetBufferPointer()[i]));
    }
    const std::string figure = SliceFigure(tf), name = Name(tf);
    std::ostringstream what;
    what << "opacity " << name << ", eq. 13 scale " << o.scale << ", exponent 1";
    const char number = figure[5];
    write(gray.GetPointer(),
          std::string(number == '2'   ? "fig2_"
                      : number == '6' ? "fig6_"
                                      : "fig8_") +
            name + ".png",
          figure,
          what.str());
    if (tf == TransferFunctionEnum::RGBGradient || tf == TransferFunctionEnum::LuvGradient ||
        tf == TransferFunctionEnum::RGBDot18 || tf == TransferFunctionEnum::LuvDot18)
    {
      // Fig. 7: the opacity as an opaque yellow-green layer over the photograph.
      auto composite = Flatten(slice);
      const double layer[3] = { 200, 230, 40 };
      for (size_t i = 0; i < n; ++i)
      {
        const double alpha = opacity->GetBufferPointer()[i];
        auto & p = composite->GetBufferPointer()[i];
        for (int c = 0; c < 3; ++c)
        {
          p[c] = static_cast<unsigned char>(std::lround((1.0 - alpha) * p[c] + alpha * layer[c]));
        }
      }
      write(composite.GetPointer(),
            "fig7_" + name + ".png",
            "Fig. 7",
            "yellow-green layer of opacity " + name + " over the slice");
    }
  }
}

/** Fig. 9-11-style renderings of the volume. */
void
WriteRenderings(const RGBImage * image,
                const OpacitySettings & options,
                const std::string & dir,
                unsigned int size,
                std::vector<Entry> & entries)
{
  using T = TransferFunctionEnum;
  struct Shot
  {
    T tf;
    std::string figure;
    double exponent;
    bool top, cut;
  };
  const std::vector<Shot> shots = { { T::L, "Fig. 9a", 1.0, false, false },
                                    { T::U, "Fig. 9b", 1.0, false, false },
                                    { T::V, "Fig. 9c", 1.0, false, false },
                                    { T::RGBGradient, "Fig. 9d", 1.0, false, false },
                                    { T::LuvGradient, "Fig. 9e", 1.0, false, false },
                                    { T::U, "Fig. 10b", 1.0, false, true },
                                    { T::RGBDot18, "Fig. 10c", 1.0, false, true },
                                    { T::LuvDot18, "Fig. 10d", 1.0, false, true },
                                    { T::LuvGradient, "Fig. 11a", 1.2, false, false },
                                    { T::LuvGradient, "Fig. 11b", 0.9, false, false },
                                    { T::LuvGradient, "Fig. 11c", 0.5, true, false },
                                    { T::LuvGradient, "Fig. 11d", 1.0, true, false } };
  for (const auto & shot : shots)
  {
    OpacitySettings o = options;
    o.tf = shot.tf;
    o.scale = itk::PhotographicTransferFunction::DefaultScale(shot.tf);
    o.exponent = shot.exponent;
    const auto render = RenderShot(image, ComputeOpacity(image, o), shot.top, shot.cut, size);
    std::string figure = shot.figure;
    std::replace(figure.begin(), figure.end(), ' ', '_');
    figure.erase(std::remove(figure.begin(), figure.end(), '.'), figure.end());
    std::ostringstream what;
    what << "rendering, opacity " << Name(shot.tf) << ", eq. 13 scale " << o.scale << ", exponent " << shot.exponent
         << ", " << (shot.top ? "top (superior) view" : "side (left) view")
         << (shot.cut ? ", cut away through the middle" : "");
    const std::string file = figure + "_" + Name(shot.tf) + ".png";
    WriteRendering(render.GetPointer(), dir + "/" + file);
    entries.push_back({ file, shot.figure, what.str() });
    std::cout << dir << "/" << file << "\n";
  }
}

/** index.html: every image with its figure and what it shows. */
void
WriteContactSheet(const std::string & dir, const std::string & input, const std::vector<Entry> & entries)
{
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>colorvol figures</title>"
       << "<style>body{font-family:sans-serif;background:#222;color:#eee}figure{display:inline-block;margin:8px;"
       << "vertical-align:top;width:280px}img{max-width:270px;background:#000}</style></head><body>\n"
       << "<h1>Ebert et al. 2002, figure set on " << input.substr(input.find_last_of('/', input.size() - 2) + 1)
       << "</h1>\n";
  for (const auto & e : entries)
  {
    html << "<figure><img src=\"" << e.file << "\" alt=\"" << e.what << "\"><figcaption><b>" << e.figure
         << "</b>: " << e.what << " <code>" << e.file << "</code></figcaption></figure>\n";
  }
  html << "</body></html>\n";
  const std::string index = dir + "/index.html";
  try
  {
    itk::WriteTextFileAtomically(html.str(), index);
  }
  catch (const itk::ExceptionObject &)
  {
    throw Failure("cannot write '" + index + "'");
  }
  std::cout << index << "\n";
}
} // namespace

int
Figures(int argc, char * argv[])
{
  Arguments a;
  if (!ParseInputCommand(argc, argv, { "--slice", "--size" }, {}, std::string(FiguresHelp) + InputHelp, a))
  {
    return 0;
  }
  if (!a.Has("-o"))
  {
    throw UsageError("-o DIR is required");
  }
  const std::string dir = a.Get("-o");
  if (!IsDirectory(dir) && ::mkdir(dir.c_str(), 0755) != 0)
  {
    throw Failure("cannot create the output folder '" + dir + "'");
  }
  OpacitySettings options; // the background
  const auto image = ReadInputWithRegion(a, &options);
  const long depth = static_cast<long>(image->GetLargestPossibleRegion().GetSize(2));
  const double zValue = a.Has("--slice") ? Number("--slice", a.Get("--slice")) : double(depth / 2);
  const long z = std::abs(zValue) < 1e9 ? std::lround(zValue) : -1;
  if (z < 0 || z >= depth)
  {
    throw Failure("--slice " + std::to_string(z) + " is outside the volume's " + std::to_string(depth) + " slices");
  }
  const double sizeValue = Number("--size", a.Get("--size", "256"));
  if (!(sizeValue >= 8 && sizeValue <= 4096))
  {
    throw UsageError("--size expects a number in 8..4096, got '" + a.Get("--size") + "'");
  }
  const auto size = static_cast<unsigned int>(std::lround(sizeValue));
  CheckVoxelBudget(double(size) * size, "a figure (--size " + a.Get("--size", "256") + ")");
  std::vector<Entry> entries;
  try
  {
    OpacitySettings sliceOptions = options;
    auto sliceRegion = image->GetLargestPossibleRegion();
    sliceRegion.SetIndex(2, sliceRegion.GetIndex(2) + z);
    sliceRegion.SetSize(2, 1);
    sliceOptions.specimen = ExtractMask(options.specimen.GetPointer(), sliceRegion);
    WriteSliceFigures(OneSlice(image, z), sliceOptions, dir, z, entries);
    WriteRenderings(image, options, dir, size, entries);
  }
  catch (const itk::ExceptionObject & e)
  {
    throw Failure(itk::ImageFileChecks::OneLine(e));
  }
  WriteContactSheet(dir, a.positional[0], entries);
  return 0;
}
} // namespace colorvol
