add_executable(test_events test_events.cpp)
target_link_libraries(test_events PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_events PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_events)

# If-equations with different unknowns per branch, sliding modes, sample intervals, pre()/time.
add_executable(test_switching test_switching.cpp)
target_link_libraries(test_switching PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_switching)

# Relations with floor()/integer()/ceil() operands: events where the step's argument crosses.
add_executable(test_step_relations test_step_relations.cpp)
target_link_libraries(test_step_relations PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_step_relations)

# Coulomb friction as a mode state machine (stick, breakaway, lock), MSL style.
add_executable(test_friction test_friction.cpp)
target_link_libraries(test_friction PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_friction)
