/*=========================================================================
 *
 *  colorvol: reading the input volume (a file or a slice stack) with the input options, and the
 *  opacity options every command shares.
 *
 *=========================================================================*/
#ifndef colorvolInput_h
#define colorvolInput_h

#include "colorvolArguments.h"

#include "itkImage.h"
#include "itkProcessObject.h"
#include "itkPhotographicOpacityImageFilter.h"
#include "itkPhotographicTransferFunction.h"
#include "itkRGBPixel.h"
#include "itkVector.h"

#include <memory>
#include <string>
#include <vector>

namespace colorvol
{
using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;
using FloatImage = itk::Image<float, 3>;
using GradientImage = itk::Image<itk::Vector<float, 3>, 3>;
using MaskImage = itk::Image<unsigned char, 3>;
using TransferFunctionEnum = itk::PhotographicTransferFunctionEnums::TransferFunction;

/** The help of the options every command that reads a volume takes. */
extern const char * const InputHelp;

/** --spacing, --direction, --region and --slices. */
struct InputOptions
{
  bool useSlices{ false };
  long sliceFirst{ 0 }, sliceLast{ 0 };
  std::vector<double> spacing;
  std::vector<double> direction;
  std::string region;
};

InputOptions
ReadInputOptions(const Arguments & a);

/** The volume \a in (a file ITK or OpenImageIO reads, or a folder, glob or printf pattern of
 * slices) with the input options applied; a file or data problem is a Failure naming it. */
RGBImage::Pointer
ReadInput(const std::string & in, const InputOptions & o);

struct OpacitySettings;

/** ReadInput, then, with --region auto, the box around the specimen (a --background medium
 * model: SpecimenMaskImageFilter on the whole volume) or around everything that is not the
 * --background color. \a settings, when given, receives ReadOpacitySettings: with --region auto
 * and a medium, those of the whole volume (the medium found once), the specimen mask cropped. */
RGBImage::Pointer
ReadInputWithRegion(const Arguments & a, OpacitySettings * settings = nullptr);

/** The in-plane sub-volume --region X,Y,W,H or center:WxH names in \a region (whole slices);
 * a bad spec is a UsageError, a box outside the slices a Failure. */
RGBImage::RegionType
InPlaneRegion(const std::string & r, const RGBImage::RegionType & region);

/** The sub-volume \a region of \a image (ITK's RegionOfInterestImageFilter). */
RGBImage::Pointer
Extract(const RGBImage * image, const RGBImage::RegionType & region);

/** --tf, --scale, --exponent, --background and --background-tolerance, resolved. */
struct OpacitySettings
{
  TransferFunctionEnum tf{ TransferFunctionEnum::LuvGradient };
  double scale{ 1.0 / 40.0 };
  double exponent{ 1.0 };
  bool suppressBackground{ true };
  itk::RGBPixel<unsigned char> background{ static_cast<unsigned char>(255) };
  double backgroundTolerance{ 12.0 }; // dE*uv
  /** --background medium or sample:X,Y,W,H: the medium found (null: a color, or none found) and
   * the line that says what was found (ReportMedium). */
  std::shared_ptr<const itk::EmbeddingMediumModel> medium;
  std::string mediumFinding;
  /** With a medium found and --specimen on or auto (the default): the specimen (SpecimenMaskImageFilter,
   * 1 inside), outside which the opacity is zero; null otherwise. */
  MaskImage::Pointer specimen;
};

/** The opacity options of \a a (a --background medium model is estimated from \a image, and its
 * specimen mask computed; with \a forTheBox, even with --specimen off). \a maskBudget (bytes, 0:
 * none): with --specimen auto a pipeline's \a image (read brick by brick) gets the mask only when
 * it takes at most an eighth of it; --specimen on refuses a mask over half of it. \a sameMedium:
 * settings read before for the same --background medium model and --specimen, whose medium and
 * mask are taken as they are. */
OpacitySettings
ReadOpacitySettings(const Arguments & a,
                    const RGBImage * image,
                    bool forTheBox = false,
                    itk::SizeValueType maskBudget = 0,
                    const OpacitySettings * sameMedium = nullptr);

/** Whether --background names a medium model (medium, sample:X,Y,W,H) rather than a color. */
bool
NamesMediumModel(const std::string & text);

/** --background medium or sample:X,Y,W,H (\a background): the model EmbeddingMediumCalculator
 * finds in \a image, into \a o (medium, mediumFinding; no medium: nothing suppressed). */
void
FindMediumModel(const Arguments & a, const RGBImage * image, const std::string & background, OpacitySettings & o);

/** The specimen of \a image inside \a o's medium (SpecimenMaskImageFilter), computed slab by slab
 * when \a image is a pipeline's output; held whole (1 byte per voxel). */
MaskImage::Pointer
ComputeSpecimenMask(const RGBImage * image, const OpacitySettings & o);

/** With a medium in \a o: its specimen mask into \a o (and its share into the finding line) as
 * --specimen says (ReadOpacitySettings' \a forTheBox and \a maskBudget). */
void
AddSpecimenMask(const Arguments & a,
                const RGBImage * image,
                bool forTheBox,
                itk::SizeValueType maskBudget,
                OpacitySettings & o);

/** The box around \a mask's nonzero voxels, 3 voxels wider on each side, within \a whole (\a whole
 * when the mask is null or empty). */
RGBImage::RegionType
SpecimenBox(const MaskImage * mask, const RGBImage::RegionType & whole);

/** \a mask's sub-volume \a region, as Extract crops the image. */
MaskImage::Pointer
ExtractMask(const MaskImage * mask, const RGBImage::RegionType & region);

/** Says what --background medium or sample: found, in one line (unless --quiet): called once every
 * option is checked, so that a failure stays the one line it is. */
void
ReportMedium(const Arguments & a, const OpacitySettings & settings);

/** --specimen and --mask, checked before any work (UsageError). */
void
CheckSpecimenOptions(const Arguments & a);

/** --mask M: writes the specimen mask of \a image (all 1 when no medium was found); a UsageError
 * unless --background names a medium model. */
void
WriteSpecimenMask(const Arguments & a, const RGBImage * image, const OpacitySettings & settings);

/** \a opacity, or, with a specimen mask in \a settings, itk::MaskImageFilter of it by the mask
 * (zero outside the specimen). */
itk::ImageSource<FloatImage>::Pointer
MaskedOpacity(itk::ImageSource<FloatImage> * opacity, const OpacitySettings & settings);

/** An input as a pipeline's output, not updated, and the filters that make it (an image holds
 * its source weakly: they live as long as this). */
struct StreamedInput
{
  RGBImage::Pointer image;
  std::vector<itk::ProcessObject::Pointer> pipeline;
  /** The bytes of decoded slices a slice stack's reader may keep (0 for other inputs). */
  itk::SizeValueType sliceCacheBytes{ 0 };
};

/** For an input the tool can generate or read region by region (phantom:WxHxD, without --region
 * auto or --direction; a slice stack without --region auto, its decoded slices kept within half
 * of \a memoryBudget; an uncompressed MetaImage or raw NRRD without --slices, --spacing, --direction or
 * --region, itk::ImageFileChecks::ReadsRegions): its pipeline, so that a consumer pulls only the
 * regions it needs; otherwise an empty one (read it with ReadInputWithRegion). */
StreamedInput
StreamInput(const Arguments & a, itk::SizeValueType memoryBudget);

/** The opacity filter of \a image for \a settings (PhotographicOpacityImageFilter), not updated:
 * its output, pulled region by region by a consumer, computes only what is asked for. */
itk::PhotographicOpacityImageFilter<RGBImage, FloatImage>::Pointer
MakeOpacityFilter(const RGBImage * image, const OpacitySettings & settings);

/** The opacity of \a image for \a settings (PhotographicOpacityImageFilter); \a gradient, when
 * given, receives the color distance gradient it was computed from. */
FloatImage::Pointer
ComputeOpacity(const RGBImage * image, const OpacitySettings & settings, GradientImage::Pointer * gradient = nullptr);

/** Refuses (Failure) a volume or rendering of more than COLORVOL_MAX_VOXELS voxels, naming
 * \a what (itk::ImageFileChecks::CheckVoxelBudget). */
void
CheckVoxelBudget(double count, const std::string & what);

/** The transfer function's name, as --tf spells it. */
std::string
Name(TransferFunctionEnum tf);
} // namespace colorvol

#endif
