# The optimisation stage: problems with known optima (closed forms and a published benchmark),
# mesh convergence, exact derivatives against finite differences, and the messages for bad problems.
add_executable(test_optim test_optim.cpp)
target_link_libraries(test_optim PRIVATE pneumo_pipeline pneumo_optim GTest::gtest_main)
target_compile_definitions(test_optim PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>"
                                              PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_optim pneumo)
gtest_discover_tests(test_optim)

# Path constraints on one variable as bounds.
add_executable(test_optim_bounds test_path_bounds.cpp)
target_link_libraries(test_optim_bounds PRIVATE pneumo_pipeline pneumo_optim GTest::gtest_main)
gtest_discover_tests(test_optim_bounds)
