# Regression against reference results: the reference folders in the Modelica Association's
# layout (Name/Name.csv, Name/comparisonSignals.txt) and the tolerance criterion a simulated
# trajectory is held to.
add_library(pneumo_regress STATIC reference_results.cpp trajectory_comparison.cpp)
target_include_directories(pneumo_regress PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_regress PUBLIC pneumo_lang)
