# Flattening tests on inline models: modifiers, names, parameters, connections, flat text.
add_executable(test_flatten test_flatten.cpp)
target_link_libraries(test_flatten PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_flatten)
