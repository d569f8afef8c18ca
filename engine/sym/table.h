// Interpolation tables that expressions can look up (linear 1-D, bilinear 2-D),
// held at their end values beyond the breakpoints.
#pragma once

#include <string>
#include <vector>

#include "engine/sym/expr.h"

namespace pneumo::sym {

struct Table {
  // How the table is printed, e.g. Pneumo.Functions.interpolateCsv("gait.csv", 2).
  std::string label;
  // 1-D: y(x). 2-D: z(x, y) with z stored row by row (x index major).
  std::vector<double> x, y, z;
  bool twoDimensional = false;
  // A column of a Modelica Standard Tables table (see runtime/standard_tables.h): y at the
  // breakpoints x, slopes d for cubic segments, and the table's settings.
  bool standard = false;
  std::vector<double> d = {};
  int smoothness = 1, extrapolation = 2, timeEvents = 1;
  double startTime = -1.0e300, shiftTime = 0.0;
};

// Value of a table op (Table1D ... Table2DdXY) at (a, b).
double tableOp(const Table& t, Op op, double a, double b);

}  // namespace pneumo::sym
