# Google Benchmark of one residual, Jacobian and root-function call, interpreted and native.
find_package(benchmark REQUIRED)
add_executable(bench_residual bench_residual.cpp)
target_link_libraries(bench_residual PRIVATE pneumo_pipeline pneumo_codegen benchmark::benchmark)
target_compile_definitions(bench_residual PRIVATE PNEUMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
