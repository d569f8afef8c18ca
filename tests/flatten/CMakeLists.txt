# Flattening tests on inline models: modifiers, names, parameters, connections, flat text.
add_executable(test_flatten test_flatten.cpp)
target_link_libraries(test_flatten PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_flatten)

# Arrays, for-equations and their errors (tests/flatten/test_arrays.cpp).
add_executable(test_arrays test_arrays.cpp)
target_link_libraries(test_arrays PRIVATE pneumo_pipeline GTest::gtest_main)
target_include_directories(test_arrays PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(test_arrays)
