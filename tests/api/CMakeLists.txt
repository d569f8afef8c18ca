# The public C++ API (include/pneumo), used as a program outside the engine would: only the
# public headers, with the `pneumo` binary run beside it for the comparisons.
add_executable(test_api test_api.cpp ${PROJECT_SOURCE_DIR}/tests/bad/run_pneumo.cpp)
target_include_directories(test_api PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(test_api PRIVATE pneumo_api GTest::gtest_main)
target_compile_definitions(test_api PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>"
                                            PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_api pneumo)
gtest_discover_tests(test_api)
