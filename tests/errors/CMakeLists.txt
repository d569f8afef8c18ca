# Error-message tests: every kind of model error with its exact location and
# wording, and the exit codes and stderr of the `pneumo` command.
add_executable(test_errors test_errors.cpp)
target_link_libraries(test_errors PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_errors PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>"
                                               PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_errors pneumo)
gtest_discover_tests(test_errors)
