# Emits C++ (and FMI wrappers) from a compiled model.
# The headers copied into every generated folder, embedded in the library.
set(PNEUMO_EMBEDDED_FILES
  runtime/channel_map.h
  runtime/comedi_device.h
  runtime/device.h
  runtime/fixed_step.h
  runtime/linear_solve.h
  runtime/newton.h
  runtime/realtime.h
  runtime/rig_loop.h
  runtime/ring_log.h
  runtime/supervisor.h
  runtime/tape_ops.h
  codegen/fmi2/fmi2FunctionTypes.h
  codegen/fmi2/fmi2Functions.h
  codegen/fmi2/fmi2TypesPlatform.h
)
set(embedded_sources "")
foreach(f ${PNEUMO_EMBEDDED_FILES})
  list(APPEND embedded_sources "${PROJECT_SOURCE_DIR}/${f}")
endforeach()
string(REPLACE ";" "," embedded_list "${PNEUMO_EMBEDDED_FILES}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DFILES=${embedded_list}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp -DFUNCTION=runtimeFiles
          -DHEADER=codegen/codegen.h -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${embedded_sources} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the runtime headers for code generation")

# The templates of the generated programs (templates.h); tests/codegen compiles the C++ ones.
set(PNEUMO_CODEGEN_TEMPLATES
  codegen/templates/sil_main.cpp
  codegen/templates/rt_main.cpp
  codegen/templates/fmu_main.cpp
  codegen/templates/cosim_main.cpp
  codegen/templates/model_cmakelists.txt
  codegen/templates/fmu_cmakelists.txt
  codegen/templates/split_cmakelists.txt
)
set(template_sources "")
foreach(f ${PNEUMO_CODEGEN_TEMPLATES})
  list(APPEND template_sources "${PROJECT_SOURCE_DIR}/${f}")
endforeach()
string(REPLACE ";" "," template_list "${PNEUMO_CODEGEN_TEMPLATES}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_templates.cpp
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DFILES=${template_list}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_templates.cpp -DFUNCTION=templateFiles
          -DHEADER=codegen/templates.h -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${template_sources} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the templates of the generated programs")

add_library(pneumo_codegen STATIC
  analysis.cpp
  code_text.cpp
  codegen.cpp
  emit_events.cpp
  emit_header.cpp
  emit_init.cpp
  emit_programs.cpp
  emit_source.cpp
  emit_support.cpp
  fmu.cpp
  function_printer.cpp
  lu_program.cpp
  native_tapes.cpp
  output_folder.cpp
  split.cpp
  system_compiler.cpp
  tape_printer.cpp
  templates.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_templates.cpp
)
target_include_directories(pneumo_codegen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_codegen PUBLIC pneumo_structure pneumo_sim ${CMAKE_DL_LIBS})
