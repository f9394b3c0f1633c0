# libcommon: one static library per part, each linking only the parts below
# it (docs/architecture.md; scripts/check_layers.py checks the includes):
#   base <- engine <- io <- scene <- analysis,   vtk on base, engine and io.
# Optional parts that need CGAL (analysis/voronoi) or VTK (vtk/) are their
# own libraries. lsccommon is every part without the optional ones.
function(lsc_part name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  list(FILTER sources EXCLUDE REGEX ".*/voronoi\\.cpp$")
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(${name} PUBLIC ${ARGN})
endfunction()

lsc_part(lscbase base Eigen3::Eigen OpenMP::OpenMP_CXX fmt::fmt)
target_compile_definitions(lscbase PUBLIC LSC_VERSION="${PROJECT_VERSION}")
lsc_part(lscengine engine lscbase)
# The engine never reads errno: sqrt becomes one instruction, without the
# check and library call for a negative argument (results unchanged). Nor
# does it trap on floating-point exceptions: the selects of the pair loop
# may then evaluate both arms, which lets it vectorise without AVX-512's
# masks (AVX2: 4 pairs per instruction; the values are IEEE as before).
target_compile_options(lscengine PRIVATE -fno-math-errno -fno-trapping-math)
lsc_part(lscio io lscengine ${HDF5_C_LIBRARIES})
target_include_directories(lscio PUBLIC ${HDF5_C_INCLUDE_DIRS})
lsc_part(lscscene scene lscio PkgConfig::TOMLPP)
lsc_part(lscanalysis analysis lscscene)
add_library(lsccommon INTERFACE)
target_link_libraries(lsccommon INTERFACE lscanalysis)

# Laguerre (radical Voronoi) cell volumes via CGAL's regular triangulation.
if(LSC_WITH_CGAL)
  find_package(CGAL REQUIRED)
  add_library(lscvoronoi STATIC ${CMAKE_CURRENT_SOURCE_DIR}/analysis/voronoi.cpp)
  target_link_libraries(lscvoronoi PUBLIC lscbase CGAL::CGAL)
endif()

# VTK export (XML files for ParaView) and off-screen rendering: libcommon/vtk/.
if(LSC_WITH_VTK)
  find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML FiltersSources
               RenderingCore RenderingOpenGL2 RenderingAnnotation RenderingFreeType IOImage)
  find_package(X11 REQUIRED)
  file(GLOB LSCVTK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vtk/*.cpp)
  add_library(lscvtk STATIC ${LSCVTK_SOURCES})
  target_link_libraries(lscvtk PUBLIC lscio ${VTK_LIBRARIES} PRIVATE X11::X11)
  vtk_module_autoinit(TARGETS lscvtk MODULES ${VTK_LIBRARIES})
endif()
