/* A polynomial and a mixed-type function for the external "C" tests (test_external_c.cpp). */
#ifndef EXT_POLY_H
#define EXT_POLY_H
#include <math.h>
/* 3 + 2 x + x^2 */
static double ext_poly(double x) { return 3.0 + 2.0 * x + x * x; }
/* k * x when on, else -k (Integer and Boolean inputs). */
static double ext_scaled(double x, int k, int on) { return on ? k * x : -k; }
#endif
