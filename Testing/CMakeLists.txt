# GoogleTest suites: one executable per filter family, each test registered with CTest.
set(COLORVOL_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder with the shared Visible Human data (tests that need it skip when it is absent)")
set(COLORVOL_TEST_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/Temporary")
file(MAKE_DIRECTORY ${COLORVOL_TEST_OUTPUT_DIR})

function(colorvol_add_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ColorVol::ColorVolume GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/Testing/ColorVolume)
  target_compile_definitions(${name} PRIVATE
    COLORVOL_SHARED_DATA_DIR="${COLORVOL_SHARED_DATA_DIR}"
    COLORVOL_BASELINE_DIR="${PROJECT_SOURCE_DIR}/Testing/Data/Baseline"
    COLORVOL_TEST_OUTPUT_DIR="${COLORVOL_TEST_OUTPUT_DIR}")
  # A family's files compile as one translation unit: ITK's headers and the filters' templates
  # are then parsed and instantiated once per executable, not once per file.
  set_target_properties(${name} PROPERTIES UNITY_BUILD ${COLORVOL_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 0)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES TIMEOUT 300)
endfunction()

include(${PROJECT_SOURCE_DIR}/cmake/ColorVolTesting.cmake)

add_subdirectory(ColorVolume)
add_subdirectory(VolumeRender)
add_subdirectory(ColorVolumeIO)
add_subdirectory(CLI)
if(TARGET colorvol AND NOT COLORVOL_BUILD_FUZZERS)
  add_subdirectory(Fuzz) # the fuzz targets replayed on their seeds and found crashes
endif()
add_subdirectory(Install)
if(COLORVOL_PYTHON_BUILT)
  add_subdirectory(Python)
  add_subdirectory(View) # colorvol view: the same interpreter drives the server and the browser
endif()

# The main job's renderer (ColorVolumeRenderExample) on the Visible Human head at 256 x 256 gives
# the render baselines, each compared per channel by colorvol_add_color_baseline_test within 2
# codes; the negative control compares the side view with its cut-away.
if(TARGET ColorVolumeRenderExample AND TARGET colorvol AND EXISTS ${COLORVOL_SHARED_DATA_DIR}/vhp-head/1020.jpg)
  set(render_out ${COLORVOL_TEST_OUTPUT_DIR}/render-example)
  file(MAKE_DIRECTORY ${render_out})
  add_test(NAME ColorVolumeRenderExample.Run
    COMMAND ColorVolumeRenderExample ${COLORVOL_SHARED_DATA_DIR}/vhp-head ${render_out} 256)
  set_tests_properties(ColorVolumeRenderExample.Run PROPERTIES FIXTURES_SETUP RenderExample TIMEOUT 600)
  foreach(tf luv_gradient luv_dot_eq18)
    foreach(view side side_cut top top_cut)
      colorvol_add_color_baseline_test(NAME ColorVolumeRenderExample.head_${tf}_${view}
        BASELINE ${PROJECT_SOURCE_DIR}/Testing/Data/Baseline/head_${tf}_${view}.png
        TEST ${render_out}/head_${tf}_${view}.png
        TOLERANCE 0.0079
        DIFF ${render_out}/head_${tf}_${view}_diff.png
        FIXTURES_REQUIRED RenderExample)
    endforeach()
  endforeach()
  colorvol_add_color_baseline_test(NAME ColorVolumeRenderExample.NegativeControl
    BASELINE ${PROJECT_SOURCE_DIR}/Testing/Data/Baseline/head_luv_gradient_side.png
    TEST ${render_out}/head_luv_gradient_side_cut.png
    TOLERANCE 0.0079
    EXPECT_DIFFERENT
    FIXTURES_REQUIRED RenderExample)
endif()

# Style: every C++ source is formatted with the repository's .clang-format (ITK 5.2's settings).
find_program(CLANG_FORMAT_EXECUTABLE NAMES clang-format clang-format-14)
if(CLANG_FORMAT_EXECUTABLE)
  file(GLOB_RECURSE COLORVOL_FORMATTED_SOURCES CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/Modules/*.h ${PROJECT_SOURCE_DIR}/Modules/*.hxx
    ${PROJECT_SOURCE_DIR}/Examples/*.h ${PROJECT_SOURCE_DIR}/Examples/*.cxx
    ${PROJECT_SOURCE_DIR}/Testing/*.h ${PROJECT_SOURCE_DIR}/Testing/*.cxx
    ${PROJECT_SOURCE_DIR}/Wrapping/*.h ${PROJECT_SOURCE_DIR}/Wrapping/*.cxx)
  add_test(NAME ClangFormat COMMAND ${CLANG_FORMAT_EXECUTABLE} --dry-run -Werror ${COLORVOL_FORMATTED_SOURCES})
endif()
