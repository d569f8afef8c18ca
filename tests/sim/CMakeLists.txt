# Tests of the simulation stage: the IDA driver on hand-written DAE systems, with and without
# the algebraic unknowns in the error test, and its vector kernels against SUNDIALS' own.
add_executable(test_sim
  ida_solver_test.cpp
  suppress_algebraic_test.cpp
  serial_kernels_test.cpp
  klu_solve_test.cpp
)
# klu.h for the direct KLU solve's test.
target_link_libraries(test_sim PRIVATE pneumo_sim SUNDIALS::KLU GTest::gtest_main)
gtest_discover_tests(test_sim)

# simulate() on small models: with and without the algebraic unknowns in the error test, with
# algebraic loops torn for IDA, with either vector kernels, and with parameter changes reaching
# the cached parameter-only instructions, restarts at sample instants, the fixed-step solvers,
# and one compiled model run on two threads at once.
add_executable(test_sim_models simulate_algebraic_test.cpp simulate_torn_loop_test.cpp
                               simulate_kernels_test.cpp simulate_parameter_version_test.cpp
                               simulate_sampled_restart_test.cpp simulate_fixed_step_test.cpp
                               simulate_shared_model_test.cpp
                               simulate_vanishing_coefficient_test.cpp
                               simulate_algebraic_jump_test.cpp)
target_link_libraries(test_sim_models PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_sim_models PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_sim_models)
