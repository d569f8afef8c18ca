# Structural analysis: matching, Dulmage-Mendelsohn and BLT ordering.
add_library(pneumo_structure STATIC matching.cpp blt.cpp compile.cpp compile_blt.cpp compile_tapes.cpp unit_algebra.cpp unit_parser.cpp unit_check.cpp tearing.cpp mode_coefficients.cpp initial_problem.cpp initial_structure.cpp
            index_reduction.cpp pantelides.cpp index_differentiation.cpp dummy_derivatives.cpp state_sets.cpp)
target_include_directories(pneumo_structure PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_structure PUBLIC pneumo_flatten)
