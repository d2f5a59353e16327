# Header-only module: one INTERFACE library, the ITK libraries it needs come with it.
add_library(ColorVolume INTERFACE)
add_library(ColorVol::ColorVolume ALIAS ColorVolume)
target_include_directories(ColorVolume INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/ColorVol>)
target_link_libraries(ColorVolume INTERFACE ${ITK_LIBRARIES})
target_compile_features(ColorVolume INTERFACE cxx_std_17)
# GCC if-converts (and so vectorises) the L*u*v* conversion loop only when it may assume that
# floating-point operations do not trap. Value-safe: IEEE results are unchanged (unlike
# -ffast-math); it only drops the preservation of FP exception side effects nobody reads.
target_compile_options(ColorVolume INTERFACE $<$<CXX_COMPILER_ID:GNU>:-fno-trapping-math>)
# Likewise value-safe: sqrt need not set errno for a negative argument (nobody reads errno; the
# kernels never pass one), so it compiles to the vector square root instead of a call.
target_compile_options(ColorVolume INTERFACE $<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>>:-fno-math-errno>)
# No contraction of a*b + c into FMA: the kernels are dispatched at run time to the baseline, AVX2
# or AVX-512 (itkColorVolumeMath.h), and without contraction every level gives bit-identical
# results, so baselines and tests do not depend on the machine.
target_compile_options(ColorVolume INTERFACE $<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>>:-ffp-contract=off>)

install(TARGETS ColorVolume EXPORT ColorVolTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ColorVol FILES_MATCHING PATTERN "*.h" PATTERN "*.hxx")
