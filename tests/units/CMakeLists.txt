# Dimensional analysis and tearing: unit-string algebra, equation checks with
# their messages, the bundled library and examples, the --strict-units flag,
# and the tearing of algebraic loops.
add_executable(test_units test_unit_algebra.cpp test_unit_check.cpp test_tearing.cpp)
target_link_libraries(test_units PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_units PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>"
                                              PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_units pneumo)
gtest_discover_tests(test_units)
