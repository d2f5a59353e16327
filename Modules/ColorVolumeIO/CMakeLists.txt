# Header-only module: OpenImageIO inside ITK (an ImageIO and its factory).
add_library(ColorVolumeIO INTERFACE)
add_library(ColorVol::ColorVolumeIO ALIAS ColorVolumeIO)
target_include_directories(ColorVolumeIO INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/ColorVol>)
# ColorVolume: its aligned pixel containers and output-buffer recycling (header-only).
target_link_libraries(ColorVolumeIO INTERFACE ColorVolume ${ITK_LIBRARIES} OpenImageIO::OpenImageIO)
target_compile_features(ColorVolumeIO INTERFACE cxx_std_17)
install(TARGETS ColorVolumeIO EXPORT ColorVolTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ColorVol FILES_MATCHING PATTERN "*.h" PATTERN "*.hxx")
