# The pipeline glue and the `pneumo` command.
add_library(pneumo_engine STATIC pipeline.cpp csv_writer.cpp output_file.cpp)
target_include_directories(pneumo_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_engine PUBLIC pneumo_flatten pneumo_structure pneumo_sim)
target_compile_definitions(pneumo_engine PRIVATE PNEUMO_COMPONENTS_DIR="${PNEUMO_COMPONENTS_DIR}")

add_executable(pneumo main.cpp control_commands.cpp linearize_command.cpp bode_command.cpp fit_command.cpp)
target_link_libraries(pneumo PRIVATE pneumo_engine pneumo_codegen pneumo_optim pneumo_control)
