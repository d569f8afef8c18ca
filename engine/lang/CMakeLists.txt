# Language front end: sources, diagnostics, lexer, parser, AST.
add_library(pneumo_lang STATIC csv_table.cpp diagnostics.cpp input_file.cpp lexer.cpp parser.cpp parse_classes.cpp
            parse_equations.cpp parse_expressions.cpp parse_algorithms.cpp system_command.cpp)
target_include_directories(pneumo_lang PUBLIC ${PROJECT_SOURCE_DIR})
