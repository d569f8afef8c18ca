# Index reduction: Pantelides, dummy derivatives and dynamic state selection on mechanical
# DAEs (pendulum, rigid cable over a pulley, slider-crank), and the `pneumo check` report.
add_executable(test_index test_index.cpp)
target_link_libraries(test_index PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_index PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>"
                                              PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_index pneumo)
gtest_discover_tests(test_index)

# StateSelect honoured in the dummy-derivative choice (closed-form oscillators).
add_executable(test_state_select test_state_select.cpp)
target_link_libraries(test_state_select PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_state_select)
