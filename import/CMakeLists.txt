# import/: part outlines from drawings.
#   tolgrasp_import  pure geometry (arcs and bulges, loop assembly, containment, the outline
#                    choice): no I/O, links core only, tested without files.
#   tolgrasp_dxf     the dxflib adapter (import/dxf_reader): the only code that reads DXF.
add_library(tolgrasp_import STATIC arc.cc containment.cc loops.cc outline_import.cc)
target_link_libraries(tolgrasp_import PUBLIC tolgrasp_core)
tolgrasp_warnings(tolgrasp_import)

# Debian's libdxflib-dev (scripts/setup): headers in /usr/include/dxflib, libdxflib.so.
find_path(DXFLIB_INCLUDE_DIR dl_dxf.h PATH_SUFFIXES dxflib REQUIRED)
find_library(DXFLIB_LIBRARY dxflib REQUIRED)
add_library(dxflib::dxflib UNKNOWN IMPORTED)
set_target_properties(dxflib::dxflib PROPERTIES
  IMPORTED_LOCATION ${DXFLIB_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${DXFLIB_INCLUDE_DIR})

add_library(tolgrasp_dxf STATIC dxf_reader.cc)
target_link_libraries(tolgrasp_dxf PUBLIC tolgrasp_import PRIVATE dxflib::dxflib)
tolgrasp_warnings(tolgrasp_dxf)
