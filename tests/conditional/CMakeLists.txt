# Conditional components and inner/outer elements, through the public API and the CLI.
add_executable(test_conditional test_conditional.cpp test_inner_outer.cpp)
target_include_directories(test_conditional PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(test_conditional PRIVATE pneumo_api GTest::gtest_main)
target_compile_definitions(test_conditional PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>")
add_dependencies(test_conditional pneumo)
gtest_discover_tests(test_conditional)
