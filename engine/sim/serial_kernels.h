// Vector kernels for SUNDIALS' serial N_Vector, compiled with the project's optimisation.
//
// Debian's libsundials 6.4.1 is built without optimisation: its serial vector operations keep
// every loop variable on the stack (about 30 instructions per element for a weighted norm), and
// on the knee rig they took a third of IDA's instructions. useOptimizedSerialKernels() points a
// serial vector's operation table at the kernels here instead. They do what SUNDIALS' own do,
// with the same special cases and the same order of every addition and multiplication, so the
// results are the same bit for bit (tests/sim/test_serial_kernels.cpp checks each against the
// library's N_V*_Serial function). IDA clones its work vectors from the vectors it is given, and a
// clone copies the table, so setting it on the vectors passed to IDAInit reaches them all.
#pragma once

#include <nvector/nvector_serial.h>

namespace pneumo::sim {

// Replaces the arithmetic, norm, fused and vector-array operations of the serial vector v
// (every operation IDA calls during a step) and the data pointer's accessor; creation,
// destruction and the other accessors stay SUNDIALS' own. v must be a serial vector (N_VNew_Serial
// or N_VMake_Serial).
void useOptimizedSerialKernels(N_Vector v);

// Whether v's operation table holds these kernels.
bool usesOptimizedSerialKernels(N_Vector v);

}  // namespace pneumo::sim
