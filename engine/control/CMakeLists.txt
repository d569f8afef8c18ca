# Control design on the compiled model: operating points, linearisation, frequency response,
# parameter estimation.
add_library(pneumo_control STATIC operating_point.cpp linearize.cpp linear_model_io.cpp frequency_response.cpp
            measurement.cpp fit_experiment.cpp fit.cpp
            fit_collocation_nlp.cpp fit_collocation.cpp)
target_include_directories(pneumo_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_control PUBLIC pneumo_structure pneumo_sim pneumo_optim Eigen3::Eigen nlohmann_json::nlohmann_json)
