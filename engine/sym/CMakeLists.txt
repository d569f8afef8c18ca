# The symbolic core: expression DAG, differentiation and the evaluation tape.
add_library(pneumo_sym STATIC expr.cpp function.cpp function_code.cpp tape.cpp table.cpp)
target_include_directories(pneumo_sym PUBLIC ${PROJECT_SOURCE_DIR})
