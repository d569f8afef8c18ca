# Code generation: generated models built with the system compiler and run
# against the interpreter (IDA), the allocation count of step(), the FMU, and the native tapes
# of simulate --compile.
add_executable(test_codegen test_codegen.cpp test_knee_sil.cpp test_channel_map.cpp test_native_tapes.cpp test_tape_printer.cpp
  test_rig_loop.cpp test_exit_paths.cpp test_fixed_step_simulate.cpp test_runtime_functions.cpp
  test_record_functions.cpp
  test_split_index.cpp)
target_link_libraries(test_codegen PRIVATE pneumo_codegen pneumo_pipeline GTest::gtest_main ${CMAKE_DL_LIBS})
target_compile_definitions(test_codegen PRIVATE
  PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PNEUMO_CODEGEN_WORK="${CMAKE_CURRENT_BINARY_DIR}/work"
  PNEUMO_CXX="${CMAKE_CXX_COMPILER}"
  PNEUMO_CMAKE="${CMAKE_COMMAND}")
gtest_discover_tests(test_codegen PROPERTIES TIMEOUT 900)

# The templates of the generated programs (codegen/templates/) compiled as they stand, against
# runtime/ and a stand-in model header, under -Wall -Wextra -Werror: a template that does not
# compile fails the build.
add_library(codegen_templates OBJECT
  ${PROJECT_SOURCE_DIR}/codegen/templates/sil_main.cpp
  ${PROJECT_SOURCE_DIR}/codegen/templates/rt_main.cpp
  ${PROJECT_SOURCE_DIR}/codegen/templates/fmu_main.cpp
  ${PROJECT_SOURCE_DIR}/codegen/templates/cosim_main.cpp)
target_include_directories(codegen_templates PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/templates ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/codegen)
target_compile_options(codegen_templates PRIVATE -Wall -Wextra -Werror)
