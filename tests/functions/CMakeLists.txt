# User functions and algorithm sections, simulated through the whole pipeline against closed
# forms and hand-computed values; Jacobians against central differences.
add_executable(test_functions test_functions.cpp)
target_link_libraries(test_functions PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_functions)

# Arrays in functions: array inputs, outputs and locals, slices, loops over elements, vectorised
# calls and arrays in a model's algorithm, against textbook and hand-computed values.
add_executable(test_function_arrays test_function_arrays.cpp)
target_link_libraries(test_function_arrays PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_function_arrays)

# when-statements in algorithm sections and short function definitions.
add_executable(test_algorithm_when test_algorithm_when.cpp)
target_link_libraries(test_algorithm_when PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_algorithm_when)

# Functions run at simulation time: loops, break, return and recursion on time-varying values,
# their Jacobians against central differences, and recursion on parameters still inlined.
add_executable(test_function_programs test_function_programs.cpp)
target_link_libraries(test_function_programs PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_function_programs)

# Records in functions run at simulation time: record inputs, outputs and nested records as the
# programs' slots, against hand-computed values; their Jacobian against central differences.
add_executable(test_record_programs test_record_programs.cpp)
target_link_libraries(test_record_programs PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_record_programs)

# Function programs built by hand, run by their compiled code: simultaneous assignments, loops,
# recursion, the bounds on loop passes and call depth, against hand-computed values.
add_executable(test_function_code test_function_code.cpp)
target_link_libraries(test_function_code PRIVATE pneumo_sym GTest::gtest_main)
gtest_discover_tests(test_function_code)

# assert() in functions run at simulation time: the error stops the run at its place and time,
# the warning is reported once, an assert on a path not taken never fails.
add_executable(test_function_asserts test_function_asserts.cpp)
target_link_libraries(test_function_asserts PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_function_asserts)
