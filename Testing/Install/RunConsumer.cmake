# Installs the ColorVol build tree into a prefix under WORK_DIR, then builds and runs the
# consumer project against that prefix with find_package(ColorVol REQUIRED).
include(${CMAKE_CURRENT_LIST_DIR}/InstallCommon.cmake)
set(prefix ${WORK_DIR}/prefix)
colorvol_install_into(${prefix})
if(NOT EXISTS ${prefix}/include/ColorVol/itkRGBToLuvImageFilter.h)
  message(FATAL_ERROR "headers were not installed under ${prefix}/include/ColorVol")
endif()
# The consumer's sources, plus every C++ block of the README's "pipeline in ten lines" section
# wrapped in main(): the README's code must compile against the installed package.
file(COPY ${CONSUMER_SOURCE_DIR}/ DESTINATION ${WORK_DIR}/src)
colorvol_readme_blocks(${README} "The pipeline in ten lines" cpp ${WORK_DIR}/blocks snippets)
if(snippets LESS 2)
  message(FATAL_ERROR "README.md's pipeline section has ${snippets} C++ blocks, expected 2")
endif()
math(EXPR last "${snippets} - 1")
foreach(i RANGE ${last})
  file(READ ${WORK_DIR}/blocks/block_${i}.txt snippet)
  file(WRITE ${WORK_DIR}/src/readme_snippet_${i}.cxx
"#include \"itkColorDistanceGradientFilter.h\"
#include \"itkColorVolumeRayCastImageFilter.h\"
#include \"itkGradientDotOpacityFilter.h\"
#include \"itkImageFileReader.h\"
#include \"itkImageFileWriter.h\"
#include \"itkOpacityTransferImageFilter.h\"
#include \"itkPhotographicOpacityImageFilter.h\"
#include \"itkRenderingFileWriter.h\"
#include \"itkRGBToLuvImageFilter.h\"
#include \"itkSliceStackImageReader.h\"
int main()
{
${snippet}
  return 0;
}
")
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${WORK_DIR}/src -B ${WORK_DIR}/build
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
  RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed: ${rc}")
endif()
execute_process(COMMAND ${WORK_DIR}/build/colorvol_consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(rc)
  message(FATAL_ERROR "the consumer failed: ${rc}")
endif()
if(NOT out MATCHES "L\\*=100")
  message(FATAL_ERROR "the consumer printed an unexpected result: ${out}")
endif()

# The consumer's color baseline tests: the three pass, the two controls of the helper fail.
execute_process(COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${WORK_DIR}/build -LE control --output-on-failure
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
message(STATUS "${out}")
if(rc OR NOT out MATCHES "100% tests passed, 0 tests failed out of 3")
  message(FATAL_ERROR "the consumer's color baseline tests failed: ${rc}")
endif()
if(NOT EXISTS ${WORK_DIR}/build/blue_near_diff.png)
  message(FATAL_ERROR "colorvol_add_color_baseline_test(DIFF) wrote no difference image")
endif()
execute_process(COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${WORK_DIR}/build -L control
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
message(STATUS "${out}")
if(NOT rc OR NOT out MATCHES "0% tests passed, 2 tests failed out of 2")
  message(FATAL_ERROR "a negative control of colorvol_add_color_baseline_test passed")
endif()
