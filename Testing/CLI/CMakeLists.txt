if(TARGET colorvol)
  colorvol_add_gtest(colorvolGTest colorvolGTest.cxx)
  target_compile_definitions(colorvolGTest PRIVATE COLORVOL_CLI="$<TARGET_FILE:colorvol>")
  target_link_libraries(colorvolGTest PRIVATE ColorVol::ColorVolumeIO) # OpenImageIO, an independent reader
  add_dependencies(colorvolGTest colorvol)
endif()
