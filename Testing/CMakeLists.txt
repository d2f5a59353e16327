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
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(ColorVolume)
add_subdirectory(VolumeRender)
add_subdirectory(ColorVolumeIO)
add_subdirectory(CLI)
if(TARGET colorvol AND NOT COLORVOL_BUILD_FUZZERS)
  add_subdirectory(Fuzz) # the fuzz targets replayed on their seeds and found crashes
endif()
add_subdirectory(Install)

# Style: every C++ source is formatted with the repository's .clang-format (ITK 5.2's settings).
find_program(CLANG_FORMAT_EXECUTABLE NAMES clang-format clang-format-14)
if(CLANG_FORMAT_EXECUTABLE)
  file(GLOB_RECURSE COLORVOL_FORMATTED_SOURCES CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/Modules/*.h ${PROJECT_SOURCE_DIR}/Modules/*.hxx
    ${PROJECT_SOURCE_DIR}/Examples/*.h ${PROJECT_SOURCE_DIR}/Examples/*.cxx
    ${PROJECT_SOURCE_DIR}/Testing/*.h ${PROJECT_SOURCE_DIR}/Testing/*.cxx)
  add_test(NAME ClangFormat COMMAND ${CLANG_FORMAT_EXECUTABLE} --dry-run -Werror ${COLORVOL_FORMATTED_SOURCES})
endif()
