# libFuzzer targets (configure with clang and -DLSC_FUZZ=ON; fuzz/run.sh does
# it): the scene parser and the HDF5 readers, with ASan and UBSan. Not part
# of the test suite; crashes they find become tests.
foreach(name fuzz_config fuzz_h5)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE lsccommon)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
