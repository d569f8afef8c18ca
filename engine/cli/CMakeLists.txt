# The `pneumo` command line: argument parsing, one file per command, CSV result files; a user
# of the public API (pneumo_api, include/pneumo) only.
add_executable(pneumo main.cpp arguments.cpp command_line.cpp check_command.cpp simulate_command.cpp
               codegen_command.cpp optimize_command.cpp linearize_command.cpp bode_command.cpp fit_command.cpp
               csv_writer.cpp output_file.cpp regress_command.cpp)
target_include_directories(pneumo PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo PRIVATE pneumo_api nlohmann_json::nlohmann_json)
