# Google Benchmark of IDA's hot vector operations: SUNDIALS' serial kernels against pneumo's.
find_package(benchmark REQUIRED)
add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE pneumo_serial_kernels benchmark::benchmark)
