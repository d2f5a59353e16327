set(DOCUMENTATION "A CPU ray-cast filter that composites the original photographic colors
with an opacity derived by the ColorVolume module (Ebert et al. 2002, sections 6-7).")

itk_module(VolumeRender
  DEPENDS
    ColorVolume
    ITKCommon
    ITKImageFilterBase
  TEST_DEPENDS
    ITKTestKernel
    ITKGoogleTest
  EXCLUDE_FROM_DEFAULT
  DESCRIPTION "${DOCUMENTATION}"
)
