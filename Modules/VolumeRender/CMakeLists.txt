# Header-only ray-casting module (the ray caster lands with the VolumeRender issue).
add_library(VolumeRender INTERFACE)
add_library(ColorVol::VolumeRender ALIAS VolumeRender)
target_include_directories(VolumeRender INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/ColorVol>)
target_link_libraries(VolumeRender INTERFACE ColorVolume)

install(TARGETS VolumeRender EXPORT ColorVolTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ColorVol FILES_MATCHING PATTERN "*.h" PATTERN "*.hxx")
