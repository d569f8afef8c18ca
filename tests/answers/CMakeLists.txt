# Stored answers: every bundled model run through the real `pneumo` binary and compared with the
# values in tests/answers/*.answer (a regression net; tests/answers/regenerate writes them).
add_executable(test_answers test_answers.cpp ${PROJECT_SOURCE_DIR}/tests/bad/run_pneumo.cpp)
target_include_directories(test_answers PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(test_answers PRIVATE GTest::gtest_main)
target_compile_definitions(test_answers PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>"
                                                PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_answers pneumo)
gtest_discover_tests(test_answers)
