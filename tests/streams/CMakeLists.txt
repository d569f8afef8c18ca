add_executable(test_streams test_streams.cpp)
target_link_libraries(test_streams PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_streams PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_streams)
