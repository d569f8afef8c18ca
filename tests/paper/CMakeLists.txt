# The paper experiments' driver on a short horizon (tuning included). It runs on the Python
# module (examples/paper/experiments.py through pneumo.sweep), so it needs pneumo_python
# (not built by tools/test-sanitizers) and carries the label "python".
if(NOT TARGET pneumo_python)
  return()
endif()
add_test(NAME PaperExperiments.QuickRunProducesTheTables
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_reproduce.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(PaperExperiments.QuickRunProducesTheTables PROPERTIES TIMEOUT 600 LABELS python
                     ENVIRONMENT "PYTHON=${PNEUMO_PYTHON_EXECUTABLE}")
