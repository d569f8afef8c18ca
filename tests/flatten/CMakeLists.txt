# Flattening tests on inline models: modifiers, names, parameters, connections, flat text.
add_executable(test_flatten test_flatten.cpp)
target_link_libraries(test_flatten PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_flatten)

# Arrays, for-equations and their errors (tests/flatten/test_arrays.cpp).
add_executable(test_arrays test_arrays.cpp)
target_link_libraries(test_arrays PRIVATE pneumo_pipeline GTest::gtest_main)
target_include_directories(test_arrays PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(test_arrays)
# Name lookup across files: import, within, deferred constructs, --model Full.Name.
add_executable(test_lookup test_lookup.cpp)
target_link_libraries(test_lookup PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_lookup PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>")
add_dependencies(test_lookup pneumo)
gtest_discover_tests(test_lookup)
# div, mod, rem, Integer(enumeration), assert() messages and levels.
add_executable(test_builtin_integer test_builtin_integer.cpp)
target_link_libraries(test_builtin_integer PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_builtin_integer PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>")
add_dependencies(test_builtin_integer pneumo)
gtest_discover_tests(test_builtin_integer)
# Expandable connectors (signal buses) through the pneumo binary (tests/flatten/test_expandable.cpp).
add_executable(test_expandable test_expandable.cpp)
target_link_libraries(test_expandable PRIVATE GTest::gtest_main)
target_include_directories(test_expandable PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_expandable PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>")
add_dependencies(test_expandable pneumo)
gtest_discover_tests(test_expandable)
# Replaceable classes and components, redeclare, constrainedby (tests/flatten/test_redeclare.cpp).
add_executable(test_redeclare test_redeclare.cpp)
target_link_libraries(test_redeclare PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_redeclare PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>")
add_dependencies(test_redeclare pneumo)
gtest_discover_tests(test_redeclare)
# Sizes from later declarations, ':' from non-constructor values, stateSelect by a parameter.
add_executable(test_array_shapes test_array_shapes.cpp)
target_link_libraries(test_array_shapes PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_array_shapes)
# assert() messages with String() in when-equations; ':' sizes from a function's result.
add_executable(test_message_and_sizes test_message_and_sizes.cpp)
target_link_libraries(test_message_and_sizes PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_message_and_sizes)
# String(x), string conditions, size-chosen if-expressions, output lists in when-equations.
add_executable(test_string_expressions test_string_expressions.cpp)
target_link_libraries(test_string_expressions PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_string_expressions)
# cardinality(), overconstrained connections, inner/outer classes, encapsulated lookup
# (tests/flatten/test_language_constructs.cpp), through the pneumo binary.
add_executable(test_language_constructs test_language_constructs.cpp)
target_link_libraries(test_language_constructs PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_language_constructs PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>")
add_dependencies(test_language_constructs pneumo)
gtest_discover_tests(test_language_constructs)
