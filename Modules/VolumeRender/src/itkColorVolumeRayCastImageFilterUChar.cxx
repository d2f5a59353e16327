/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The caster for 8-bit color, float opacity and float RGBA output, compiled once for the project's own
// programs (ColorVolRayCastInstances; see itkColorVolumeRayCastImageFilter.h).
#include "itkColorVolumeRayCastImageFilter.h"

namespace itk
{
template class ColorVolumeRayCastImageFilter<Image<RGBPixel<unsigned char>, 3>,
                                             Image<float, 3>,
                                             Image<RGBAPixel<float>, 2>>;
} // end namespace itk
