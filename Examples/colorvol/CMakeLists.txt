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
  colorvolCompare.cxx
  colorvolView.cxx
  colorvolViewSession.cxx
  ${CMAKE_CURRENT_BINARY_DIR}/colorvolViewPage.cxx)
target_include_directories(colorvol_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Position-independent: the Python module (Wrapping/Python) links it too.
set_target_properties(colorvol_commands PROPERTIES UNITY_BUILD ${COLORVOL_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 0
  POSITION_INDEPENDENT_CODE ON)
target_link_libraries(colorvol_commands PUBLIC ColorVolRayCastInstances ColorVol::ColorVolumeIO)

# colorvol view: cpp-httplib (Debian's libcpp-httplib-dev) is its HTTP server; its page (view/) is
# built into the tool.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(colorvol_commands PRIVATE PkgConfig::CPPHTTPLIB)
set(view_page_files ${CMAKE_CURRENT_SOURCE_DIR}/view/index.html ${CMAKE_CURRENT_SOURCE_DIR}/view/view.js
  ${CMAKE_CURRENT_SOURCE_DIR}/view/view.css)
string(REPLACE ";" "|" view_page_list "${view_page_files}")
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/colorvolViewPage.cxx
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/colorvolViewPage.cxx "-DFILES=${view_page_list}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedViewPage.cmake
  DEPENDS ${view_page_files} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedViewPage.cmake
  COMMENT "Building colorvol view's page into the tool" VERBATIM)

add_executable(colorvol main.cxx)
target_link_libraries(colorvol PRIVATE colorvol_commands)
add_executable(ColorVol::colorvol ALIAS colorvol) # the name installed packages export
install(TARGETS colorvol EXPORT ColorVolTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
