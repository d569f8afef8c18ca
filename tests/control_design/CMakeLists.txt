# Control design (engine/control): linearisation against closed forms, frequency responses,
# the linear model written as JSON and as Modelica, and the commands' errors.
add_executable(test_control_design test_linearize.cpp test_bode.cpp test_fit.cpp
                                   test_fit_uneven.cpp test_fit_collocation.cpp)
target_link_libraries(test_control_design PRIVATE pneumo_pipeline pneumo_control GTest::gtest_main)
target_compile_definitions(test_control_design PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>"
                                                       PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_control_design pneumo)
gtest_discover_tests(test_control_design)
