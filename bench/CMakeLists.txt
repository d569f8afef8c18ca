# Benchmarks: pneumo against hand-written IDA + KLU programs.
foreach(part handwritten tape kernels)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()

# The engine-core benchmark run once as a test: pneumo and the hand-written programs must solve
# the same problems (tank; chains with flat orifices, three-way connections and two-port
# volumes): run_bench.sh exits 3 when a solution differs by more than 1e-4, 1 when a program
# fails or its Jacobian check against finite differences does.
if(PNEUMO_BUILD_TESTS)
  add_test(NAME Bench.PneumoSolvesWhatTheHandWrittenProgramsSolve
           COMMAND bash ${PROJECT_SOURCE_DIR}/bench/run_bench.sh ${PROJECT_BINARY_DIR} --repeats 1)
endif()
