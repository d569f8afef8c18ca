# Hand-written IDA + KLU programs solving the benchmark models directly (with SUNDIALS' vector
# kernels, or with --pneumo-kernels pneumo's, engine/sim/serial_kernels.h).
foreach(name tank chain sampled knee_openloop)
  add_executable(bench_${name}_handwritten ${name}_handwritten.cpp)
  target_link_libraries(bench_${name}_handwritten
    PRIVATE SUNDIALS::ida SUNDIALS::nvecserial SUNDIALS::sunmatrixsparse SUNDIALS::sunlinsolklu
            pneumo_serial_kernels)
endforeach()
