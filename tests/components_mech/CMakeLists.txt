# Mechanics, sensors and signal sources of the component library, each against an
# independent reference (closed forms, hand calculations).
add_executable(test_components_mech test_components_mech.cpp)
target_link_libraries(test_components_mech PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_components_mech PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_components_mech)
