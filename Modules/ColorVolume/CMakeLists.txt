# Header-only module: one INTERFACE library, the ITK libraries it needs come with it.
add_library(ColorVolume INTERFACE)
add_library(ColorVol::ColorVolume ALIAS ColorVolume)
target_include_directories(ColorVolume INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/ColorVol>)
target_link_libraries(ColorVolume INTERFACE ${ITK_LIBRARIES})
target_compile_features(ColorVolume INTERFACE cxx_std_17)

include(GNUInstallDirs)
install(TARGETS ColorVolume EXPORT ColorVolTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ColorVol FILES_MATCHING PATTERN "*.h" PATTERN "*.hxx")
