# The seed paper's experiments in simulation (examples/paper/reproduce runs them).
add_executable(paper_experiments paper_experiments.cpp)
target_link_libraries(paper_experiments PRIVATE pneumo_pipeline)
target_compile_definitions(paper_experiments PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
