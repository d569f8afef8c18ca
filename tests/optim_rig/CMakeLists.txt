# The knee rig's optimisation problems (models/KneeRig/KneeFlex*.mo): the smooth plant is
# index 1 and event-free, its parts against closed forms and conservation laws, and the replay
# of valve commands from a trajectory table; the problems solved on coarse meshes, and the
# closed loop on the library rig.
add_executable(test_optim_rig test_optim_rig.cpp)
target_link_libraries(test_optim_rig PRIVATE pneumo_pipeline pneumo_optim GTest::gtest_main)
target_compile_definitions(test_optim_rig PRIVATE PNEUMO_EXE="$<TARGET_FILE:pneumo>"
                                                  PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  PNEUMO_CXX="${CMAKE_CXX_COMPILER}")
add_dependencies(test_optim_rig pneumo)
gtest_discover_tests(test_optim_rig)
