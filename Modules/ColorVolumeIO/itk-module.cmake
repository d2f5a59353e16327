set(DOCUMENTATION "OpenImageIO inside ITK: an ImageIO (and its factory) so that ImageFileReader
and ImageFileWriter read and write every format OpenImageIO handles (JPEG, PNG incl. palette,
8/16-bit TIFF, OpenEXR).")

itk_module(ColorVolumeIO
  DEPENDS
    ColorVolume
    ITKCommon
    ITKIOImageBase
  TEST_DEPENDS
    ITKTestKernel
    ITKGoogleTest
  EXCLUDE_FROM_DEFAULT
  DESCRIPTION "${DOCUMENTATION}"
)
# External dependency: OpenImageIO 2.4 (Debian: libopenimageio-dev).
