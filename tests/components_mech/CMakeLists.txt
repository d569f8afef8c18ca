# Mechanics, sensors and signal sources of the component library, each against an
# independent reference (closed forms, hand calculations).
add_executable(test_components_mech test_components_mech.cpp)
target_link_libraries(test_components_mech PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_components_mech PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_components_mech)

# The sampled input/output blocks (Pneumo.SampledIO) and the knee's Coulomb friction.
add_executable(test_sampled_io test_sampled_io.cpp)
target_link_libraries(test_sampled_io PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_sampled_io)

# Pneumo's flanges on the MSL's components (runs with MSL_DIR set, skipped otherwise).
add_executable(test_msl_flanges test_msl_flanges.cpp)
target_link_libraries(test_msl_flanges PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_msl_flanges PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_msl_flanges)
