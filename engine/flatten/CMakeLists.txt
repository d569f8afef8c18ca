# Instantiation and flattening: library lookup, modifiers, connections.
add_library(pneumo_flatten STATIC library.cpp flat_model.cpp flatten.cpp instantiate.cpp variables.cpp
            expressions.cpp builtins.cpp equations.cpp connections.cpp streams.cpp optimica.cpp
            functions.cpp function_records.cpp function_arrays.cpp function_programs.cpp
            algorithms.cpp algorithm_when.cpp arrays.cpp array_shapes.cpp
            array_expressions.cpp when_actions.cpp array_builtins.cpp conditional.cpp inner_outer.cpp expandable.cpp
            redeclare.cpp strings.cpp standard_tables.cpp cardinality.cpp
            overconstrained.cpp external_c.cpp external_library.cpp external_objects.cpp
            initial_parameters.cpp)
target_include_directories(pneumo_flatten PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_flatten PUBLIC pneumo_lang pneumo_sym ${CMAKE_DL_LIBS})
