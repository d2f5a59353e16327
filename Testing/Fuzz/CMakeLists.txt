# Fuzzing: four fuzz targets, built two ways.
#  - COLORVOL_BUILD_FUZZERS=ON (clang; scripts/run-fuzzers.sh): libFuzzer programs
#    <target> with AddressSanitizer and UndefinedBehaviorSanitizer.
#  - otherwise (the test suite): ColorVolumeFuzzReplay runs each target once on its seeds and on
#    every input that once crashed, Testing/Data/Fuzz/<target>/.

# The command-line tool as a function (ColorvolMain, from the tool's command library) and the
# fuzzers' shared set-up.
if(NOT TARGET colorvol_commands)
  message(FATAL_ERROR "the fuzz targets run the tool's commands: configure with COLORVOL_BUILD_EXAMPLES=ON")
endif()
add_library(ColorVolumeFuzzSupport STATIC ColorVolumeFuzzInitialize.cxx)
target_include_directories(ColorVolumeFuzzSupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ColorVolumeFuzzSupport PUBLIC colorvol_commands)

set(COLORVOL_FUZZ_TARGETS colorvolArgumentsFuzzer colorvolOptionsFuzzer colorvolSliceStackFuzzer
  itkOpenImageIOImageIOFuzzer)
if(COLORVOL_BUILD_FUZZERS)
  foreach(target ${COLORVOL_FUZZ_TARGETS})
    add_executable(${target} ${target}.cxx)
    target_link_libraries(${target} PRIVATE ColorVolumeFuzzSupport)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
else()
  set(sources ColorVolumeFuzzReplayMain.cxx)
  foreach(target ${COLORVOL_FUZZ_TARGETS})
    list(APPEND sources ${target}.cxx)
    set_source_files_properties(${target}.cxx PROPERTIES COMPILE_DEFINITIONS
      "LLVMFuzzerInitialize=${target}Initialize;LLVMFuzzerTestOneInput=${target}TestOneInput")
  endforeach()
  add_executable(ColorVolumeFuzzReplay ${sources})
  target_link_libraries(ColorVolumeFuzzReplay PRIVATE ColorVolumeFuzzSupport)
  foreach(target ${COLORVOL_FUZZ_TARGETS})
    add_test(NAME fuzz.${target}.SeedsAndFoundCrashes
      COMMAND ColorVolumeFuzzReplay ${target} ${PROJECT_SOURCE_DIR}/Testing/Data/Fuzz/${target})
    set_tests_properties(fuzz.${target}.SeedsAndFoundCrashes PROPERTIES
      ENVIRONMENT "TMPDIR=${COLORVOL_TEST_OUTPUT_DIR}" TIMEOUT 600)
  endforeach()
endif()
