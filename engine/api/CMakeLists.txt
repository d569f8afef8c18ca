# The public C++ API (include/pneumo/*.h): a loaded model, its parameters, simulation to
# columns or a row callback, the check report, code generation and optimisation, on top of
# the pipeline the command line uses.
add_library(pneumo_api STATIC errors.cpp model.cpp simulation.cpp actions.cpp)
target_include_directories(pneumo_api PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_api PRIVATE pneumo_engine pneumo_codegen pneumo_optim)
