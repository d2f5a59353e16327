# Finds OpenImageIO 2.4 and repairs Debian's target, which lists /usr/include/opencv4 even when
# OpenCV is not installed (CMake rejects a missing include folder at generate time).
find_package(OpenImageIO 2.4 CONFIG REQUIRED)
get_target_property(_colorvol_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_colorvol_oiio_existing)
foreach(_dir IN LISTS _colorvol_oiio_includes)
  if(EXISTS "${_dir}")
    list(APPEND _colorvol_oiio_existing "${_dir}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_colorvol_oiio_existing}")
