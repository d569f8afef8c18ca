# Results and files: the `pneumo` binary on full devices, FIFOs, device nodes, symbolic links,
# inputs named as -o, concurrent runs, codegen folders with the user's files, inputs that are
# not regular files, quoted CSV headers, bad numbers and a damaged --compile cache.
add_executable(test_cli test_results_and_files.cpp)
target_link_libraries(test_cli PRIVATE GTest::gtest_main)
target_include_directories(test_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_cli PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>"
                                            PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_cli pneumo)
gtest_discover_tests(test_cli)
