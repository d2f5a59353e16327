# Module graph, as ITK's Modules/Remote expects it. The project builds as plain CMake
# (Debian's installed ITK has no ITKModuleExternal); this file documents the dependencies.
set(DOCUMENTATION "Filters that derive opacity from photographic color volumes:
RGB to CIE L*u*v* conversion and its inverse, the color distance gradient (Ebert et al. 2002,
eq. 10-12), gradient dot product opacity (eq. 16-18), component opacity windows and the final
opacity transfer (eq. 13).")

itk_module(ColorVolume
  DEPENDS
    ITKCommon
    ITKImageFilterBase
    ITKImageIntensity
    ITKConnectedComponents
    ITKBinaryMathematicalMorphology
    ITKMathematicalMorphology
    ITKLabelMap
  TEST_DEPENDS
    ITKTestKernel
    ITKGoogleTest
    ITKImageCompose
    ITKImageGrid
    ITKIOPNG
    ITKIOJPEG
    ITKIOMeta
  EXCLUDE_FROM_DEFAULT
  DESCRIPTION "${DOCUMENTATION}"
)
