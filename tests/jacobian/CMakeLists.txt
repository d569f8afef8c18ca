# The symbolic Jacobian of every example and model file against finite differences.
add_executable(test_jacobian test_jacobian.cpp)
target_link_libraries(test_jacobian PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_jacobian PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_jacobian)
