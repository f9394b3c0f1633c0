find_package(benchmark REQUIRED)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE lsccommon benchmark::benchmark)
endforeach()

# The lsc side of the side-by-side benchmark against LIGGGHTS and LAMMPS.
add_executable(lsc_peer_run ${CMAKE_CURRENT_SOURCE_DIR}/peers/lsc_peer_run.cpp)
target_link_libraries(lsc_peer_run PRIVATE lsccommon)

# The cross-core cache-line time, printed beside the side-by-side runs.
add_executable(lsc_core_latency ${CMAKE_CURRENT_SOURCE_DIR}/peers/core_latency.cpp)
target_link_libraries(lsc_core_latency PRIVATE OpenMP::OpenMP_CXX)
