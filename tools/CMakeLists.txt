# One executable per tools/lsc-*.cpp; each only wires library calls.
file(GLOB TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lsc-*.cpp)
set(LSC_TOOLS "")
foreach(src ${TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE lsccommon CLI11::CLI11)
  list(APPEND LSC_TOOLS ${name})
endforeach()

# VTK tools (tools/vtk/lsc-*.cpp), only when the lscvtk library is built.
if(TARGET lscvtk)
  file(GLOB VTK_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vtk/lsc-*.cpp)
  foreach(src ${VTK_TOOL_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE lscvtk CLI11::CLI11)
    list(APPEND LSC_TOOLS ${name})
  endforeach()
endif()

# lsc-profiles: the Laguerre-cell packing fraction needs lscvoronoi (CGAL).
if(TARGET lscvoronoi)
  target_link_libraries(lsc-profiles PRIVATE lscvoronoi)
else()
  target_compile_definitions(lsc-profiles PRIVATE LSC_NO_CGAL)
endif()

# cmake --install build --prefix PREFIX: the programs (C++ and Python) in
# PREFIX/bin; the scenes, the Python reader module, the paper's targets and
# Makefile.runs with the scripts its recipes call in PREFIX/share/lsc (the
# Python tools look for the module there; make -f PREFIX/share/lsc/Makefile.runs
# runs a study with the programs of PREFIX/bin).
install(TARGETS ${LSC_TOOLS} RUNTIME DESTINATION bin)
install(PROGRAMS lsc-plot lsc-report lsc-summary lsc-compare lsc-accuracy lsc-shapes DESTINATION bin)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/python/lsc DESTINATION share/lsc/python PATTERN __pycache__ EXCLUDE)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/pipelines/ DESTINATION share/lsc/pipelines USE_SOURCE_PERMISSIONS)
install(FILES ${CMAKE_SOURCE_DIR}/Makefile.runs DESTINATION share/lsc)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/scripts/inflight.py ${CMAKE_SOURCE_DIR}/scripts/settings-stamp.sh
        DESTINATION share/lsc/scripts)
install(FILES ${CMAKE_SOURCE_DIR}/data/paper_targets.toml DESTINATION share/lsc/data)
