# Unit tests of the symbolic core.
add_executable(test_sym test_expr.cpp test_diff.cpp test_tape.cpp test_ops.cpp)
target_link_libraries(test_sym PRIVATE pneumo_sym GTest::gtest_main)
gtest_discover_tests(test_sym)
