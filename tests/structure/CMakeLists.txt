# Structural-analysis tests: matching, Dulmage-Mendelsohn, BLT.
add_executable(test_structure test_matching.cpp test_blt.cpp test_mode_coefficients.cpp)
target_link_libraries(test_structure PRIVATE pneumo_structure GTest::gtest_main)
gtest_discover_tests(test_structure)
