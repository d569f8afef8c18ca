# IDA's vector arithmetic, compiled with optimisation (serial_kernels.h); its own library so that
# the hand-written benchmark programs can use it too.
add_library(pneumo_serial_kernels STATIC serial_kernels.cpp)
target_include_directories(pneumo_serial_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_serial_kernels PUBLIC SUNDIALS::nvecserial)

# The simulation stage: the IDA driver, initialisation and the simulation run.
add_library(pneumo_sim STATIC
  ida_solver.cpp
  ida_diagnostics.cpp
  ida_projection.cpp
  ida_roots.cpp
  klu_solve.cpp
  fixed_step_solver.cpp
  simulate.cpp
  dae_run.cpp
  parameters.cpp
  run.cpp
  run_events.cpp
  run_jumps.cpp
  run_mixed_relations.cpp
  run_messages.cpp
  initialization.cpp
  sparse_lu.cpp
  state_selection.cpp
)
target_include_directories(pneumo_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_sim
  PUBLIC
    SUNDIALS::ida
    SUNDIALS::nvecserial
    SUNDIALS::sunmatrixsparse
    SUNDIALS::sunlinsolklu
    pneumo_serial_kernels
    pneumo_structure
  PRIVATE
    # klu.h and libklu, for the initialisation's Newton method.
    SUNDIALS::KLU
)
