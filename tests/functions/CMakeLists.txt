# User functions and algorithm sections, simulated through the whole pipeline against closed
# forms and hand-computed values; Jacobians against central differences.
add_executable(test_functions test_functions.cpp)
target_link_libraries(test_functions PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_functions)
