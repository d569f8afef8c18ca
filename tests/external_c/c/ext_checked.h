/* A function that reports bad input with ModelicaFormatError (test_external_c.cpp). */
#ifndef EXT_CHECKED_H
#define EXT_CHECKED_H
#include <math.h>
#include "ModelicaUtilities.h"
static double ext_checked_sqrt(double x) {
  if (x < 0) ModelicaFormatError("ext_checked_sqrt: negative argument %g", x);
  return sqrt(x);
}
#endif
