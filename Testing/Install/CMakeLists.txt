# Installs this build into a prefix inside the build folder, then configures, builds and runs a
# tiny consumer project against it with find_package(ColorVol).
add_test(NAME ColorVolInstallConsumer
  COMMAND ${CMAKE_COMMAND}
    -DCOLORVOL_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DREADME=${PROJECT_SOURCE_DIR}/README.md
    -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/RunConsumer.cmake)
set_tests_properties(ColorVolInstallConsumer PROPERTIES TIMEOUT 600)

# The Python package installed into a prefix's site-packages: imported from there, the README's
# Python blocks run against it.
if(COLORVOL_PYTHON_BUILT)
  add_test(NAME ColorVolInstallPython
    COMMAND ${CMAKE_COMMAND}
      -DCOLORVOL_BINARY_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/python-work
      -DREADME=${PROJECT_SOURCE_DIR}/README.md
      -DPYTHON=${COLORVOL_PYTHON_EXECUTABLE}
      -DPYTHON_INSTALL_DIR=${COLORVOL_PYTHON_INSTALL_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/RunPython.cmake)
  set_tests_properties(ColorVolInstallPython PROPERTIES TIMEOUT 600)
endif()
