# Bad-input catalogue: every tests/bad/*.mo file is run through the real `pneumo` binary
# and must give its exact first stderr line and exit code (its header says which); and
# interrupted or failing runs keep their rows in an OUT.csv.part that says where they stopped.
add_executable(test_bad test_bad.cpp test_interrupt.cpp run_pneumo.cpp)
target_link_libraries(test_bad PRIVATE GTest::gtest_main)
target_compile_definitions(test_bad PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>"
                                            PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_bad pneumo)
gtest_discover_tests(test_bad)
