# The simulation stage: the IDA driver (more sources join this list later).
add_library(pneumo_sim STATIC
  ida_solver.cpp
  serial_kernels.cpp
  simulate.cpp
  initialization.cpp
  state_selection.cpp
)
target_include_directories(pneumo_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pneumo_sim
  PUBLIC
    SUNDIALS::ida
    SUNDIALS::nvecserial
    SUNDIALS::sunmatrixsparse
    SUNDIALS::sunlinsolklu
    pneumo_structure
  PRIVATE
    # klu.h and libklu, for the initialisation's Newton method.
    SUNDIALS::KLU
)
