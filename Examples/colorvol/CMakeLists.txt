# The command-line tool: one file per command, the options, reading and writing, all calling the
# modules. The commands are a library so that the fuzzers run the tool as a function
# (ColorvolMain); main.cxx adds the signal handlers.
add_library(colorvol_commands STATIC
  colorvolArguments.cxx
  colorvolInput.cxx
  colorvolSpecimen.cxx
  colorvolOutput.cxx
  colorvolMain.cxx
  colorvolRender.cxx
  colorvolRenderJob.cxx
  colorvolRenderOptions.cxx
  colorvolOpacity.cxx
  colorvolPhantom.cxx
  colorvolFigures.cxx
  colorvolRankTF.cxx
  colorvolCompare.cxx)
target_include_directories(colorvol_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Position-independent: the Python module (Wrapping/Python) links it too.
set_target_properties(colorvol_commands PROPERTIES UNITY_BUILD ${COLORVOL_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 0
  POSITION_INDEPENDENT_CODE ON)
target_link_libraries(colorvol_commands PUBLIC ColorVol::VolumeRender ColorVol::ColorVolumeIO)

add_executable(colorvol main.cxx)
target_link_libraries(colorvol PRIVATE colorvol_commands)
add_executable(ColorVol::colorvol ALIAS colorvol) # the name installed packages export
install(TARGETS colorvol EXPORT ColorVolTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
