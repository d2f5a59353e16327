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
/** The same caster for float RGB color (the Python package's float32 and uint16 input). */
using FloatColorRenderCaster = itk::
  ColorVolumeRayCastImageFilter<itk::Image<itk::RGBPixel<float>, 3>, FloatImage, itk::Image<itk::RGBAPixel<float>, 2>>;

/** The options of colorvol render that take a value, and its flags (besides the input options). */
extern const std::vector<std::string> RenderOptions;
extern const std::vector<std::string> RenderFlags;

/** For RenderCaster and FloatColorRenderCaster: --view, --up, --size, --zoom, --perspective, --sample-distance,
 * --shading, --shadows. */
template <typename TCaster>
void
SetCamera(const Arguments & a, TCaster * caster);

/** --crop and --clip. */
template <typename TCaster>
void
SetCutAways(const Arguments & a, TCaster * caster);

/** --memory-budget and --brick-size. */
template <typename TCaster>
void
SetBricking(const Arguments & a, TCaster * caster);
} // namespace colorvol

#endif
