# One GoogleTest executable per tests/<part>/test_*.cpp (the folders mirror
# libcommon/), registered with ctest; tests/pipeline/ holds the tests of the
# programs, Make recipes and Python tools.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src ${TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE lsccommon GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # scenes.hpp
  target_compile_definitions(${name} PRIVATE LSC_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                             LSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
if(TARGET lscvoronoi)
  target_link_libraries(test_voronoi PRIVATE lscvoronoi)
else()
  target_compile_definitions(test_voronoi PRIVATE LSC_NO_CGAL)  # built without CGAL: tests skip
endif()
if(TARGET lscvtk)
  target_link_libraries(test_vtk PRIVATE lscvtk)
  add_dependencies(test_vtk lsc-vtk lsc-render)  # the test also runs the tools
else()
  target_compile_definitions(test_vtk PRIVATE LSC_NO_VTK)  # built without VTK: tests skip
endif()
# test_profiles: Laguerre crystals need lscvoronoi; the tool tests run lsc-profiles.
if(TARGET lscvoronoi)
  target_link_libraries(test_profiles PRIVATE lscvoronoi)
else()
  target_compile_definitions(test_profiles PRIVATE LSC_NO_CGAL)
endif()
add_dependencies(test_profiles lsc-profiles)
# The tiny study through Makefile.runs (needs every tool built).
add_test(NAME study_makefile COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_study.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(study_makefile PROPERTIES TIMEOUT 600 RESOURCE_LOCK makefile_build)
# Make follows the settings (stamps per stage).
add_test(NAME make_follows_settings COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_make_settings.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(make_follows_settings PROPERTIES TIMEOUT 600 RESOURCE_LOCK makefile_build)
# The shape study's target on the tiny scene (AR 1 and 3, two fills each).
add_test(NAME make_shapes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_shapes.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(make_shapes PROPERTIES TIMEOUT 600 RESOURCE_LOCK makefile_build)
# A shear carried to a new machine (scripts/inflight.py) continues bit for bit.
add_test(NAME inflight_shear COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_inflight.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(inflight_shear PROPERTIES TIMEOUT 600 RESOURCE_LOCK makefile_build)
# The ParaView state script in Debian's ParaView, fetched and unpacked (scripts/paraview.sh).
if(TARGET lscvtk)
  add_test(NAME paraview_state COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_paraview.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(paraview_state PROPERTIES TIMEOUT 600)
endif()
# The gold files (tests/regression/README.md): each stage's output of the
# gold cases, bit for bit on a build of the gold's signature; skipped (77)
# after a layout check on another compiler or CPU type.
if(TARGET lscvoronoi)
  set(LSC_GOLD_CGAL ON)
else()
  set(LSC_GOLD_CGAL OFF)
endif()
add_test(NAME regression_gold COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_gold.sh ${CMAKE_BINARY_DIR}/bin
                                      ${CMAKE_CXX_COMPILER} ${LSC_NATIVE} ${CMAKE_BUILD_TYPE} ${LSC_GOLD_CGAL})
set_tests_properties(regression_gold PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
# The README's "One case by hand" commands, pasted into a shell.
add_test(NAME readme_by_hand COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_readme.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
# cmake --install into a fresh prefix, and the programs run from there.
add_test(NAME install_tree COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_install.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
# The Python reader module (python/lsc) on h5py-written fixtures.
add_test(NAME python_reader COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_python_lsc.py)
# Every C++ file as the tree's .clang-format has it (Debian's clang-format).
file(GLOB_RECURSE FORMAT_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/libcommon/*.[ch]pp ${CMAKE_SOURCE_DIR}/tools/*.[ch]pp ${CMAKE_SOURCE_DIR}/tests/*.[ch]pp
     ${CMAKE_SOURCE_DIR}/bench/*.[ch]pp ${CMAKE_SOURCE_DIR}/fuzz/*.[ch]pp)
add_test(NAME format_check COMMAND clang-format --dry-run --Werror ${FORMAT_SOURCES})
# The parts of libcommon/ include one way (scripts/check_layers.py).
add_test(NAME layering COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/check_layers.py ${CMAKE_SOURCE_DIR})
# The error measures of the accuracy sweeps, and the sweep machinery on the tiny scene.
add_test(NAME accuracy_measures COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_accuracy.py)
add_test(NAME accuracy_quick COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_accuracy_quick.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(accuracy_quick PROPERTIES TIMEOUT 600 RESOURCE_LOCK makefile_build)

# The report's verdict rules and the seed combination (Python, Debian's python3).
add_test(NAME report_claims COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_report.py)
# The fill combination's intervals cover the truth of synthetic studies (python/lsc/stats.py).
add_test(NAME fill_statistics COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_stats.py)
