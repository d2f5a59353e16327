# The example programs the main command runs: ITK pipelines of the toolkit's classes.
add_executable(ColorVolumeSliceExample ColorVolumeSliceExample.cxx)
target_link_libraries(ColorVolumeSliceExample PRIVATE ColorVol::ColorVolume ColorVol::ColorVolumeIO)

add_executable(ColorVolumeRenderExample ColorVolumeRenderExample.cxx)
target_link_libraries(ColorVolumeRenderExample PRIVATE ColorVolRayCastInstances ColorVol::ColorVolumeIO)

# The command-line tool.
add_subdirectory(colorvol)
