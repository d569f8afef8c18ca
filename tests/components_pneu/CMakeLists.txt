# Pneumatic components of the library (Media, Sources, Restrictions, Valves, Chambers,
# Actuators) through the whole pipeline, against formulas, closed forms and RK4 references.
add_executable(test_components_pneu test_components_pneu.cpp)
target_link_libraries(test_components_pneu PRIVATE pneumo_pipeline GTest::gtest_main)
target_compile_definitions(test_components_pneu PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_components_pneu)
# GCC 12 reports a false -Wrestrict in std::string concatenation (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_components_pneu PRIVATE -Wno-restrict)
endif()
# Pneumo.Lines.Hose: wave travel time, closed-end doubling, telegraph equation, N = 1, balances.
add_executable(test_hose test_hose.cpp)
target_link_libraries(test_hose PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_hose)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_hose PRIVATE -Wno-restrict)
endif()

# The replaceable medium and force laws: Nitrogen against its sources, redeclared media against
# closed forms, redeclared force laws against their formulas.
add_executable(test_replaceable test_replaceable.cpp)
target_link_libraries(test_replaceable PRIVATE pneumo_pipeline GTest::gtest_main)
gtest_discover_tests(test_replaceable)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_replaceable PRIVATE -Wno-restrict)
endif()
