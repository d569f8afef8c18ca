# Tests of the simulation stage: the IDA driver on hand-written DAE systems, with and without
# the algebraic unknowns in the error test.
add_executable(test_sim
  ida_solver_test.cpp
  suppress_algebraic_test.cpp
)
target_link_libraries(test_sim PRIVATE pneumo_sim GTest::gtest_main)
gtest_discover_tests(test_sim)

# simulate() on small models: with and without the algebraic unknowns in the error test, and
# with algebraic loops torn for IDA.
add_executable(test_sim_models simulate_algebraic_test.cpp simulate_torn_loop_test.cpp)
target_link_libraries(test_sim_models PRIVATE pneumo_engine GTest::gtest_main)
gtest_discover_tests(test_sim_models)
