add_executable(test_rig test_rig.cpp test_rig_passive.cpp test_rig_variants.cpp)
target_link_libraries(test_rig PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_rig PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_rig)
