# colorvol view's tests, one CTest test per pytest file: the HTTP server (frames, the copied
# command, bad parameters, Host and Origin checks, cancelling, a flood of requests) and the page
# in Debian's chromium, headless, driven by Selenium (chromium-driver, python3-selenium).
file(GLOB view_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(file ${view_tests})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME View.${name}
    COMMAND ${COLORVOL_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
      --basetemp=${COLORVOL_TEST_OUTPUT_DIR}/pytest/view-${name} ${file})
  # RUN_SERIAL: the flood and cancel tests measure the server, not the machine's other tests.
  set_tests_properties(View.${name} PROPERTIES TIMEOUT 900 RUN_SERIAL ON
    ENVIRONMENT "COLORVOL_TOOL=$<TARGET_FILE:colorvol>;COLORVOL_SHARED_DATA_DIR=${COLORVOL_SHARED_DATA_DIR};COLORVOL_TEST_OUTPUT_DIR=${COLORVOL_TEST_OUTPUT_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
