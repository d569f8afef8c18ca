# Initialisation: steady states, initial equations, free parameters, over- and
# under-determined initial systems, homotopy, and `--init steady` on the command line.
add_executable(test_init test_init.cpp)
target_link_libraries(test_init PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_init PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>")
add_dependencies(test_init pneumo)
gtest_discover_tests(test_init)

# Causal (BLT) initialisation, redundant initial equations, discrete initial equations.
add_executable(test_causal_init test_causal_init.cpp)
target_link_libraries(test_causal_init PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_causal_init)
