# The Python module `pneumo` (docs/python.md): the pybind11 binding of the public C++ API
# (pneumo_api) as pneumo/_pneumo*.so, next to the pure-Python parts copied from python/pneumo,
# all in ${PROJECT_BINARY_DIR}/python so that PYTHONPATH=build/python finds the package.
# Debian's pybind11 is built for Debian's /usr/bin/python3 (with python3-numpy and -pandas);
# prefer it to another python3 earlier on PATH (pyenv shims and the like).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found (Debian: pybind11-dev): the Python module is not built")
  return()
endif()

# A shared module links the static engine libraries, so they must be position independent.
# -fno-semantic-interposition keeps the code GCC makes for them as it is for the executables
# (-fPIE): calls between the engine's own functions may still be inlined.
function(pneumo_make_pic target)
  get_target_property(type ${target} TYPE)
  get_target_property(done ${target} PNEUMO_PIC_DONE)
  if(done OR NOT type STREQUAL "STATIC_LIBRARY")
    return()
  endif()
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON PNEUMO_PIC_DONE ON)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-semantic-interposition>)
  get_target_property(deps ${target} LINK_LIBRARIES)
  foreach(dep IN LISTS deps)
    if(TARGET ${dep})
      pneumo_make_pic(${dep})
    endif()
  endforeach()
endfunction()
pneumo_make_pic(pneumo_api)

set(PNEUMO_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
pybind11_add_module(pneumo_python MODULE binding.cpp)
target_link_libraries(pneumo_python PRIVATE pneumo_api)
set_target_properties(pneumo_python PROPERTIES OUTPUT_NAME _pneumo
                      LIBRARY_OUTPUT_DIRECTORY ${PNEUMO_PYTHON_DIR}/pneumo)

# The pure-Python parts, copied on every build (so an edit is picked up by `cmake --build`).
file(GLOB pneumo_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pneumo/*.py)
set(copied)
foreach(src IN LISTS pneumo_python_sources)
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${PNEUMO_PYTHON_DIR}/pneumo/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${PNEUMO_PYTHON_DIR}/pneumo/${name}
                     DEPENDS ${src} VERBATIM)
  list(APPEND copied ${PNEUMO_PYTHON_DIR}/pneumo/${name})
endforeach()
add_custom_target(pneumo_python_sources ALL DEPENDS ${copied})
add_dependencies(pneumo_python pneumo_python_sources)
set(PNEUMO_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "")
