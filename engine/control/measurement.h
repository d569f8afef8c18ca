// Measured trajectories for `pneumo fit`: a CSV file with a time column and one column per
// variable, read with the location of every cell for messages.
#pragma once

#include <string>
#include <vector>

#include "engine/lang/diagnostics.h"

namespace pneumo::control {

struct Measurement {
  std::string path;
  // The column names after time, and where each is written (invalid for data made in memory).
  std::vector<std::string> columns;
  std::vector<lang::SourceLoc> columnLoc;
  std::vector<double> time;
  // values[c][r]: column c at time[r].
  std::vector<std::vector<double>> values;
  // Where the time of row r is written.
  std::vector<lang::SourceLoc> rowLoc;
};

// Reads "time,name,..." then rows of numbers (blank lines and lines starting with # are
// skipped). Throws lang::ModelError at the file, line and column of what is wrong: a header
// not starting with time, a cell that is not a number, a row of the wrong length, time not
// increasing, fewer than two rows.
Measurement readMeasurement(lang::SourceManager& sources, const std::string& path);

}  // namespace pneumo::control
