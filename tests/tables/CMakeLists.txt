add_executable(test_tables test_tables.cpp)
target_link_libraries(test_tables PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_tables PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_tables)

add_executable(test_standard_tables test_standard_tables.cpp)
target_link_libraries(test_standard_tables PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_standard_tables PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_standard_tables)
