# Golden tests: the examples simulated through the whole pipeline (flatten, compile, IDA)
# against closed-form solutions.
add_executable(test_golden test_golden.cpp)
target_link_libraries(test_golden PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_golden PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_golden)
