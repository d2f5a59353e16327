# Header-only ray-casting module.
add_library(VolumeRender INTERFACE)
add_library(ColorVol::VolumeRender ALIAS VolumeRender)
target_include_directories(VolumeRender INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/ColorVol>)
target_link_libraries(VolumeRender INTERFACE ColorVolume)

install(TARGETS VolumeRender EXPORT ColorVolTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ColorVol FILES_MATCHING PATTERN "*.h" PATTERN "*.hxx")

# The caster's two common instances (8-bit and float color, float opacity, float RGBA output),
# compiled once for the project's own programs instead of in each of them: every one that links
# this library declares them extern (COLORVOL_RAYCAST_EXTERN_INSTANCES), which takes the caster's
# templates (all its marches on every instruction set) out of their compilation. Not installed:
# a downstream project instantiates the header-only filter itself.
add_library(ColorVolRayCastInstances STATIC
  src/itkColorVolumeRayCastImageFilterUChar.cxx
  src/itkColorVolumeRayCastImageFilterFloat.cxx)
set_target_properties(ColorVolRayCastInstances PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(ColorVolRayCastInstances PUBLIC VolumeRender)
target_compile_definitions(ColorVolRayCastInstances INTERFACE COLORVOL_RAYCAST_EXTERN_INSTANCES)
