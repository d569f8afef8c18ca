# The optimisation stage: problem statement, collocation, the Ipopt interface and the driver.
add_library(pneumo_optim STATIC problem.cpp collocation.cpp transcription.cpp ipopt_nlp.cpp optimize.cpp)
target_include_directories(pneumo_optim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_optim PUBLIC pneumo_structure pneumo_sim PkgConfig::IPOPT)
