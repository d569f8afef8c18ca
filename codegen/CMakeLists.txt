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
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${embedded_sources} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the runtime headers for code generation")

add_library(pneumo_codegen STATIC
  codegen.cpp
  compiler.cpp
  fmu.cpp
  lu_program.cpp
  native_tapes.cpp
  output_folder.cpp
  split.cpp
  tape_printer.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp
)
target_include_directories(pneumo_codegen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_codegen PUBLIC pneumo_structure pneumo_sim ${CMAKE_DL_LIBS})
