# The Python package colorvol: the extension module _colorvol (pybind11) over the modules and the
# tool's option handling, and the package's Python files. In the build tree the package is
# ${CMAKE_BINARY_DIR}/Wrapping/Python/colorvol (PYTHONPATH=<build>/Wrapping/Python); cmake
# --install puts it into ${COLORVOL_PYTHON_INSTALL_DIR} under the prefix.

# The interpreter: Python3_EXECUTABLE when given, else the first python3 that imports numpy (the
# python3 on a PATH can be a separate interpreter, such as pyenv's, that does not see Debian's
# python3-numpy; Debian's own is then /usr/bin/python3).
if(NOT Python3_EXECUTABLE)
  find_program(_colorvol_path_python NAMES python3 NO_CACHE)
  foreach(candidate ${_colorvol_path_python} /usr/bin/python3)
    if(EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE _colorvol_numpy OUTPUT_QUIET ERROR_QUIET)
      if(_colorvol_numpy EQUAL 0)
        set(Python3_EXECUTABLE "${candidate}" CACHE FILEPATH "The Python the bindings are built for")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND)
  message(STATUS "colorvol Python package: not built (no Python 3 with development files and NumPy)")
  return()
endif()
# pybind11 (Debian's pybind11-dev) with the interpreter found above.
set(PYBIND11_PYTHON_VERSION ${Python3_VERSION})
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG)
if(NOT pybind11_FOUND)
  message(STATUS "colorvol Python package: not built (pybind11-dev missing)")
  return()
endif()
set(COLORVOL_PYTHON_BUILT ON PARENT_SCOPE)
set(COLORVOL_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/colorvol)
# NO_EXTRAS: no link-time optimisation (the filters are templates compiled in these files; LTO
# only lengthens the link) and no stripping.
pybind11_add_module(_colorvol NO_EXTRAS
  src/colorvolPythonModule.cxx
  src/colorvolPythonArrays.cxx
  src/colorvolPythonRun.cxx
  src/colorvolPythonColor.cxx
  src/colorvolPythonOpacity.cxx
  src/colorvolPythonRender.cxx
  src/colorvolPythonInput.cxx)
target_include_directories(_colorvol PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(_colorvol PRIVATE colorvol_commands)
set_target_properties(_colorvol PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# The package's Python files beside the extension in the build tree.
file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/colorvol/*.py)
set(package_copies)
foreach(source ${package_sources})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${package_dir}/${name}
    DEPENDS ${source})
  list(APPEND package_copies ${package_dir}/${name})
endforeach()
add_custom_target(colorvol_python ALL DEPENDS ${package_copies} _colorvol)

# site-packages (or Debian's dist-packages) of this Python, relative to the install prefix.
execute_process(COMMAND ${Python3_EXECUTABLE} -c
  "import sysconfig, os, sys; print('lib/python%d.%d/%s' % (sys.version_info[0], sys.version_info[1], os.path.basename(sysconfig.get_path('platlib'))))"
  OUTPUT_VARIABLE _colorvol_site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(COLORVOL_PYTHON_INSTALL_DIR "${_colorvol_site}" CACHE STRING
  "Where cmake --install puts the package colorvol, relative to the prefix (the interpreter's site-packages)")
install(TARGETS _colorvol LIBRARY DESTINATION ${COLORVOL_PYTHON_INSTALL_DIR}/colorvol)
install(FILES ${package_sources} DESTINATION ${COLORVOL_PYTHON_INSTALL_DIR}/colorvol)
