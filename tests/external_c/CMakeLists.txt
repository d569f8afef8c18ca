# External "C" functions compiled with the system C compiler and loaded: our own C sources
# (c/), a library of them linked through the Library annotation, ModelicaError, missing
# libraries and a missing compiler, against hand-computed values and closed forms.
enable_language(C)
add_library(ext_sum SHARED c/ext_sum.c)
set_target_properties(ext_sum PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib)
add_executable(test_external_c test_external_c.cpp)
target_link_libraries(test_external_c PRIVATE pneumo_codegen pneumo_pipeline GTest::gtest_main)
add_dependencies(test_external_c ext_sum pneumo)
target_compile_definitions(test_external_c PRIVATE
  PNEUMO_EXTC_SOURCES="${CMAKE_CURRENT_SOURCE_DIR}/c"
  PNEUMO_EXTC_LIBRARY="${CMAKE_CURRENT_BINARY_DIR}/lib"
  PNEUMO_EXTC_CACHE="${CMAKE_CURRENT_BINARY_DIR}/cache"
  PNEUMO_EXE="$<TARGET_FILE:pneumo>")
gtest_discover_tests(test_external_c)
