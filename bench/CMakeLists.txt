# Benchmarks: pneumo against hand-written IDA + KLU programs.
foreach(part handwritten tape kernels)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()

# The engine-core benchmark run once as a test: pneumo and the hand-written programs must solve
# the same problems (tank; chains with flat orifices, three-way connections and two-port
# volumes): bench/cases/engine-core exits 3 when a solution differs by more than 1e-4, 1 when a
# program fails or its Jacobian check against finite differences does. No time is asserted.
# The reporting (bench/common.sh, tools/perf-report) on fixed results, and every driver's
# --help and --dry-run, so that the drivers do not rot.
if(PNEUMO_BUILD_TESTS)
  set(bench_scratch ${PROJECT_BINARY_DIR}/bench-tests)
  add_test(NAME Bench.PneumoSolvesWhatTheHandWrittenProgramsSolve
           COMMAND bash ${PROJECT_SOURCE_DIR}/bench/cases/engine-core ${PROJECT_BINARY_DIR}
                   --repeats 1 --out ${bench_scratch}/engine-core.json)
  add_test(NAME Bench.PerfReportWritesThePageFromDriverResults
           COMMAND bash ${PROJECT_SOURCE_DIR}/bench/tests/check_report.sh ${bench_scratch}/report)
  add_test(NAME Bench.EveryDriverAnswersHelpAndDryRun
           COMMAND bash ${PROJECT_SOURCE_DIR}/bench/tests/check_drivers.sh ${PROJECT_BINARY_DIR}
                   ${bench_scratch}/drivers)
endif()
