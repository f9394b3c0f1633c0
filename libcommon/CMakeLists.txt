# Every .cpp in this folder is part of the engine library; optional modules
# that need VTK or CGAL live in their own libraries below.
file(GLOB LIBCOMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER LIBCOMMON_SOURCES EXCLUDE REGEX ".*/(vtk_|voronoi).*\\.cpp$")
add_library(lsccommon STATIC ${LIBCOMMON_SOURCES})
target_include_directories(lsccommon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(lsccommon PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX fmt::fmt
                      PkgConfig::TOMLPP ${HDF5_C_LIBRARIES})
target_include_directories(lsccommon PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(lsccommon PUBLIC LSC_VERSION="${PROJECT_VERSION}")

# Laguerre (radical Voronoi) cell volumes via CGAL's regular triangulation.
if(LSC_WITH_CGAL)
  find_package(CGAL REQUIRED)
  add_library(lscvoronoi STATIC ${CMAKE_CURRENT_SOURCE_DIR}/voronoi.cpp)
  target_link_libraries(lscvoronoi PUBLIC lsccommon CGAL::CGAL)
endif()

# VTK export (XML files for ParaView) and off-screen rendering: libcommon/vtk_*.cpp.
if(LSC_WITH_VTK)
  find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML FiltersSources
               RenderingCore RenderingOpenGL2 RenderingAnnotation RenderingFreeType IOImage)
  find_package(X11 REQUIRED)
  file(GLOB LSCVTK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vtk_*.cpp)
  add_library(lscvtk STATIC ${LSCVTK_SOURCES})
  target_link_libraries(lscvtk PUBLIC lsccommon ${VTK_LIBRARIES} PRIVATE X11::X11)
  vtk_module_autoinit(TARGETS lscvtk MODULES ${VTK_LIBRARIES})
endif()
