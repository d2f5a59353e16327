# The color conversion family: RGB to L*u*v* and back, and the color profiles.
colorvol_add_gtest(itkRGBToLuvImageFilterGTest
  itkRGBToLuvImageFilterGTest.cxx
  itkLuvToRGBImageFilterGTest.cxx
  itkColorProfileGTest.cxx)
# The kernels and what they stand on: every (kernel, instruction level) pair, fast math,
# allocators and the output buffer recycler.
colorvol_add_gtest(ColorVolumeKernelsGTest
  ColorVolumeKernelLevelsGTest.cxx
  itkColorVolumeFastMathGTest.cxx
  itkColorVolumeAllocatorsGTest.cxx
  itkColorVolumeOutputBufferRecyclerGTest.cxx)
target_link_libraries(ColorVolumeKernelsGTest PRIVATE ColorVol::VolumeRender)
target_include_directories(ColorVolumeKernelsGTest PRIVATE ${PROJECT_SOURCE_DIR}/Testing/VolumeRender)
colorvol_add_gtest(itkColorDistanceGradientFilterGTest itkColorDistanceGradientFilterGTest.cxx)
colorvol_add_gtest(itkGradientDotOpacityFilterGTest itkGradientDotOpacityFilterGTest.cxx)
# The component and eq. 13 opacity filters.
colorvol_add_gtest(itkOpacityTransferImageFilterGTest
  itkOpacityTransferImageFilterGTest.cxx
  itkComponentOpacityImageFilterGTest.cxx)
colorvol_add_gtest(ColorVolumeRegressionGTest ColorVolumeRegressionGTest.cxx)
colorvol_add_gtest(itkPhotographicPhantomImageSourceGTest itkPhotographicPhantomImageSourceGTest.cxx)
# The photographic opacity family: the composite feature and opacity filters, background
# suppression and the calculators around it, label boundaries and their score.
colorvol_add_gtest(ColorVolumePhotographicGTest
  itkPhotographicTransferFunctionGTest.cxx
  itkPhotographicFeatureImageFilterGTest.cxx
  itkPhotographicOpacityImageFilterGTest.cxx
  itkBackgroundSuppressionImageFilterGTest.cxx
  itkEmbeddingMediumCalculatorGTest.cxx
  itkSpecimenMaskImageFilterGTest.cxx
  itkBorderColorCalculatorGTest.cxx
  itkForegroundRegionCalculatorGTest.cxx
  itkLabelBoundaryImageFilterGTest.cxx
  itkBoundaryScoreCalculatorGTest.cxx)

# Wrong component counts are compile-time errors: compile each case and expect its message.
get_target_property(colorvol_include_dirs ColorVolume INTERFACE_INCLUDE_DIRECTORIES)
foreach(case 0 1 2 3)
  add_test(NAME ColorVolumeWrongPixelTypes.Case${case}
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -DCOLORVOL_CASE=${case}
      "-I$<JOIN:${colorvol_include_dirs};${ITK_INCLUDE_DIRS},;-I>"
      ${CMAKE_CURRENT_SOURCE_DIR}/ColorVolumeWrongPixelTypes.cxx
    COMMAND_EXPAND_LISTS)
endforeach()
set_tests_properties(ColorVolumeWrongPixelTypes.Case1 PROPERTIES
  PASS_REGULAR_EXPRESSION "RGBToLuv needs a 3-component input pixel")
set_tests_properties(ColorVolumeWrongPixelTypes.Case2 PROPERTIES
  PASS_REGULAR_EXPRESSION "output pixel needs one component per image axis")
set_tests_properties(ColorVolumeWrongPixelTypes.Case3 PROPERTIES
  PASS_REGULAR_EXPRESSION "RGBToLuv needs a 3-component output pixel")
