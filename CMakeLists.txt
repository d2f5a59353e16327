cmake_minimum_required(VERSION 3.25)
# C must be enabled: ITK's configuration checks HDF5 with the C compiler.
project(ColorVol VERSION 0.1.0 DESCRIPTION "ITK filters for volume rendering photographic color volumes" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COLORVOL_BUILD_TESTING "Build the GoogleTest suites" ON)
option(COLORVOL_BUILD_EXAMPLES "Build the example programs" ON)
option(COLORVOL_BUILD_BENCHMARKS "Build the Google Benchmark programs (Testing/Benchmarks)" OFF)
option(COLORVOL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The test families and the tool's commands are one file per class or command; built as one
# translation unit per executable they compile in a fraction of the time (each file still
# compiles on its own: -DCOLORVOL_UNITY_BUILD=OFF).
option(COLORVOL_UNITY_BUILD "Compile each test executable and the tool's command library as one translation unit" ON)
option(COLORVOL_BUILD_FUZZERS "Build the libFuzzer targets (Testing/Fuzz; clang only, with ASan + UBSan)" OFF)
if(COLORVOL_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "COLORVOL_BUILD_FUZZERS needs clang (CXX=clang++): libFuzzer is part of clang")
  endif()
  # Coverage instrumentation everywhere (the tool and the filters), sanitizers that abort on the
  # first error: each finding becomes a crash libFuzzer saves (pointer-overflow recoverable for
  # scripts/ubsan-suppressions.txt, as under COLORVOL_SANITIZE).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fsanitize-recover=pointer-overflow -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(COLORVOL_SANITIZE)
  # Every UBSan report halts, except pointer-overflow, which stays recoverable so that
  # scripts/ubsan-suppressions.txt can name ITK 5.2's own (its scanline filters' offsets on an
  # image without a buffer); any other pointer-overflow report still halts (halt_on_error=1).
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
    -fsanitize-recover=pointer-overflow)
  add_link_options(-fsanitize=address,undefined)
endif()

# The ITK modules the toolkit and its examples use. The IO modules listed here are the ones
# whose factories UseITK registers, so every reader/writer in this project can open them.
set(COLORVOL_ITK_COMPONENTS
  ITKCommon
  ITKImageFilterBase
  ITKImageIntensity
  ITKImageGrid
  ITKImageCompose
  ITKConnectedComponents
  ITKBinaryMathematicalMorphology
  ITKMathematicalMorphology
  ITKLabelMap
  ITKTestKernel
  ITKIOImageBase
  ITKIOPNG
  ITKIOJPEG
  ITKIOTIFF
  ITKIOMeta
  ITKIONRRD
  ITKIONIFTI
)
find_package(ITK 5.2 REQUIRED COMPONENTS ${COLORVOL_ITK_COMPONENTS})
# Must come before add_subdirectory: it generates the IO factory registration that every
# reader and writer relies on (without it: "no registered IO factories" at run time).
include(${ITK_USE_FILE})
if(COLORVOL_BUILD_FUZZERS)
  # Debian's ITK 5.2 headers accept only GCC; see the shim.
  add_compile_options("SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/Testing/Fuzz/ClangITKCompilerDetection.h")
endif()

# OpenImageIO: the ColorVolumeIO module's ImageIO, and per-channel comparison of color baselines
# (ITK's comparison reads RGB as luminance).
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/ColorVolOpenImageIO.cmake)

include(GNUInstallDirs)
add_subdirectory(Modules/ColorVolume)
add_subdirectory(Modules/ColorVolumeIO)
add_subdirectory(Modules/VolumeRender)

if(COLORVOL_BUILD_EXAMPLES)
  add_subdirectory(Examples)
endif()

# The Python package (pybind11 bindings over the modules and the tool's options).
option(COLORVOL_BUILD_PYTHON "Build the Python package colorvol (Wrapping/Python)" ON)
if(COLORVOL_BUILD_PYTHON AND TARGET colorvol_commands AND NOT COLORVOL_BUILD_FUZZERS AND NOT COLORVOL_SANITIZE)
  add_subdirectory(Wrapping/Python)
endif()

if(COLORVOL_BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)

  include(GoogleTest)
  add_subdirectory(Testing)
endif()

if(COLORVOL_BUILD_BENCHMARKS)
  add_subdirectory(Testing/Benchmarks)
endif()

if(COLORVOL_BUILD_FUZZERS)
  add_subdirectory(Testing/Fuzz)
endif()

# ---- install: headers + an exported CMake package (find_package(ColorVol)) ----
include(CMakePackageConfigHelpers)
set(COLORVOL_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/ColorVol)
install(EXPORT ColorVolTargets NAMESPACE ColorVol:: DESTINATION ${COLORVOL_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/ColorVolConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ColorVolConfig.cmake
  INSTALL_DESTINATION ${COLORVOL_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ColorVolConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES
  cmake/ColorVolOpenImageIO.cmake
  cmake/ColorVolTesting.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/ColorVolConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/ColorVolConfigVersion.cmake
  DESTINATION ${COLORVOL_INSTALL_CMAKEDIR})
