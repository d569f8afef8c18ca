/* An array library for the external "C" tests (test_external_c.cpp), linked as libext_sum. */
#include <stddef.h>

/* The sum of u[0..n-1]. */
double ext_sum(const double* u, int n) {
  double s = 0.0;
  int i;
  for (i = 0; i < n; ++i) s += u[i];
  return s;
}

/* y[i] = (i + 1) * u[i] for the n elements, and the sizes' sum as an Integer output (the
   default mapping: each array followed by its size). */
void ext_ramp(const double* u, size_t nu, double* y, size_t ny, int* count) {
  size_t i;
  for (i = 0; i < nu && i < ny; ++i) y[i] = (double)(i + 1) * u[i];
  *count = (int)(nu + ny);
}
