# The Python package's pytest suites, one CTest test per file, with the interpreter the package
# was built for. They compare the bindings with the C++ filters (ColorVolPythonReference, the tool)
# and with NumPy formulas; files go into the build tree.
add_executable(ColorVolPythonReference ColorVolPythonReference.cxx)
target_link_libraries(ColorVolPythonReference PRIVATE ColorVolRayCastInstances ColorVol::ColorVolume)

file(MAKE_DIRECTORY ${COLORVOL_TEST_OUTPUT_DIR}/pytest)
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(file ${python_tests})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME Python.${name}
    COMMAND ${COLORVOL_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
      --basetemp=${COLORVOL_TEST_OUTPUT_DIR}/pytest/${name} ${file})
  set_tests_properties(Python.${name} PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/Wrapping/Python;COLORVOL_TOOL=$<TARGET_FILE:colorvol>;COLORVOL_PYTHON_REFERENCE=$<TARGET_FILE:ColorVolPythonReference>;COLORVOL_SHARED_DATA_DIR=${COLORVOL_SHARED_DATA_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
