cmake_minimum_required(VERSION 3.25)
project(pneumo VERSION 0.1.0 LANGUAGES CXX)

# Options, prefixed as the project's own.
option(PNEUMO_BUILD_TESTS "Build the test suite" ON)
option(PNEUMO_BUILD_BENCH "Build the benchmarks" ON)
option(PNEUMO_WERROR "Treat compiler warnings as errors" OFF)
option(PNEUMO_BUILD_PYTHON "Build the Python module pneumo (needs pybind11)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra)
if(PNEUMO_WERROR)
  add_compile_options(-Werror)
endif()

# Third-party parts, all from Debian packages.
find_package(SUNDIALS 6 REQUIRED COMPONENTS ida nvecserial sunmatrixsparse sunlinsolklu)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# Where the bundled component library lives, baked into the engine.
set(PNEUMO_COMPONENTS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/components")

add_subdirectory(runtime)
add_subdirectory(engine)
add_subdirectory(codegen)
if(PNEUMO_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(PNEUMO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(PNEUMO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
