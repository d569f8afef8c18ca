# pneumo regress: the comparison criterion on hand-made trajectories (engine/regress), and the
# command on a small library of examples with closed-form answers written by the test
# (match, differs, fails, events, --only, -j, --time limit, --update).
add_executable(test_regress test_trajectory_comparison.cpp test_regress_command.cpp)
target_link_libraries(test_regress PRIVATE pneumo_regress GTest::gtest_main)
target_include_directories(test_regress PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_regress PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>")
add_dependencies(test_regress pneumo)
gtest_discover_tests(test_regress)
