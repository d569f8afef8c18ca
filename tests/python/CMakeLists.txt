# The Python module's tests (pytest, Debian's python3-pytest), one ctest entry per file so they
# run in parallel; pytest's exit status is the test's, so its failures fail ctest. Each file
# gets its own scratch folder under the build tree (--basetemp), never a fixed /tmp path.
# Labelled "python"; not built where the module is not (PNEUMO_BUILD_PYTHON=OFF, no pybind11:
# tools/test-sanitizers turns it off, since an ASan-built module cannot load into an
# uninstrumented python3).
if(NOT TARGET pneumo_python)
  return()
endif()
set(python_tests module sweep dask plot tuning)
foreach(name IN LISTS python_tests)
  add_test(NAME Python.${name}
           COMMAND ${PNEUMO_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   --basetemp=${CMAKE_CURRENT_BINARY_DIR}/scratch-${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(Python.${name} PROPERTIES
    LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PNEUMO_EXE=$<TARGET_FILE:pneumo>;PNEUMO_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
