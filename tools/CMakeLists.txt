# One executable per tools/lsc-*.cpp; each only wires library calls.
file(GLOB TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lsc-*.cpp)
foreach(src ${TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE lsccommon CLI11::CLI11)
endforeach()

# VTK tools (tools/vtk/lsc-*.cpp), only when the lscvtk library is built.
if(TARGET lscvtk)
  file(GLOB VTK_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vtk/lsc-*.cpp)
  foreach(src ${VTK_TOOL_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE lscvtk CLI11::CLI11)
  endforeach()
endif()

# lsc-profiles: the Laguerre-cell packing fraction needs lscvoronoi (CGAL).
if(TARGET lscvoronoi)
  target_link_libraries(lsc-profiles PRIVATE lscvoronoi)
else()
  target_compile_definitions(lsc-profiles PRIVATE LSC_NO_CGAL)
endif()
