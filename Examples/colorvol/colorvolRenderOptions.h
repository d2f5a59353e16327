/*=========================================================================
 *
 *  colorvol render's options: the camera, the cut-aways and the bricking, parsed onto the ray
 *  caster (the command and the options fuzzer share them).
 *
 *=========================================================================*/
#ifndef colorvolRenderOptions_h
#define colorvolRenderOptions_h

#include "colorvolArguments.h"
#include "colorvolInput.h"

#include "itkColorVolumeRayCastImageFilter.h"
#include "itkRGBAPixel.h"

#include <string>
#include <vector>

namespace colorvol
{
/** The caster of colorvol render: float premultiplied RGBA, from which the file gets its format's
 * convention exactly (WriteRendering). */
using RenderCaster = itk::ColorVolumeRayCastImageFilter<RGBImage, FloatImage, itk::Image<itk::RGBAPixel<float>, 2>>;

/** The options of colorvol render that take a value, and its flags (besides the input options). */
extern const std::vector<std::string> RenderOptions;
extern const std::vector<std::string> RenderFlags;

/** --view, --up, --size, --zoom, --perspective, --sample-distance, --shading, --shadows. */
void
SetCamera(const Arguments & a, RenderCaster * caster);

/** --crop and --clip. */
void
SetCutAways(const Arguments & a, RenderCaster * caster);

/** --memory-budget and --brick-size. */
void
SetBricking(const Arguments & a, RenderCaster * caster);
} // namespace colorvol

#endif
