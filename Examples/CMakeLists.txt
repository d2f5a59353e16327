add_executable(ColorVolumeSliceExample ColorVolumeSliceExample.cxx)
target_link_libraries(ColorVolumeSliceExample PRIVATE ColorVol::ColorVolume ColorVol::ColorVolumeIO)
target_include_directories(ColorVolumeSliceExample PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(ColorVolumeRenderExample ColorVolumeRenderExample.cxx)
target_link_libraries(ColorVolumeRenderExample PRIVATE ColorVol::VolumeRender ColorVol::ColorVolumeIO)
target_include_directories(ColorVolumeRenderExample PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The command-line tool.
add_executable(colorvol colorvol.cxx)
target_link_libraries(colorvol PRIVATE ColorVol::VolumeRender ColorVol::ColorVolumeIO)
target_include_directories(colorvol PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
install(TARGETS colorvol RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
