# The pipeline from a model file to a flat model (load, parse, flatten with the libraries), and
# the consistent point code generation starts from (initial_point.h); the tests and benchmarks
# use it too.
add_library(pneumo_pipeline STATIC pipeline.cpp initial_point.cpp)
target_include_directories(pneumo_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_pipeline PUBLIC pneumo_flatten pneumo_structure pneumo_sim)
target_compile_definitions(pneumo_pipeline PRIVATE PNEUMO_COMPONENTS_DIR="${PNEUMO_COMPONENTS_DIR}")

# The public C++ API (include/pneumo/*.h): a flat and a loaded model, its parameters,
# simulation to columns or a row callback, the check report, code generation, optimisation
# and control design; the `pneumo` command line is its user.
add_library(pneumo_api STATIC errors.cpp flat_model.cpp model.cpp simulation.cpp actions.cpp
            control.cpp regress.cpp)
target_include_directories(pneumo_api PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_api PRIVATE pneumo_pipeline pneumo_codegen pneumo_optim pneumo_control pneumo_regress)
