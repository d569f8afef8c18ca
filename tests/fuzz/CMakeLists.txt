# libFuzzer targets (configure with -DPNEUMO_FUZZ=ON and clang; tools/fuzz does it all).
# The engine libraries are built with -fsanitize=fuzzer-no-link for coverage; the targets
# link libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PNEUMO_FUZZ needs clang++ (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
foreach(target fuzz_parse fuzz_flatten fuzz_check)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE pneumo_pipeline)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
