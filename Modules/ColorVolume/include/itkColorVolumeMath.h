/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeMath_h
#define itkColorVolumeMath_h

/** Forwarding header for code that includes it: every helper of the ColorVolume filters, one
 * header per concern.
 * - itkColorVolumeDispatch.h: instruction-set levels and the runtime dispatch of kernels;
 * - itkColorVolumeFastMath.h: the CIE constants and the fast cube roots;
 * - itkColorVolumePowerCurve.h: a transfer curve's power for float input, in float lanes;
 * - itkColorVolumeAllocators.h: line- and huge-page-aligned blocks, containers and allocators;
 * - itkColorVolumeOutputBufferRecycler.h: output buffers reused across updates;
 * - itkColorVolumeStreamingStores.h: writing outputs larger than the caches;
 * - itkColorVolumeImageFilter.h: the pipeline overrides every ColorVolume filter shares. */
#include "itkColorVolumeAllocators.h"
#include "itkColorVolumeDispatch.h"
#include "itkColorVolumeFastMath.h"
#include "itkColorVolumeImageFilter.h"
#include "itkColorVolumeOutputBufferRecycler.h"
#include "itkColorVolumePowerCurve.h"
#include "itkColorVolumeStreamingStores.h"

#endif
