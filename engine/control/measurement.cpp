#include "engine/control/measurement.h"

#include <cmath>
#include <cstdlib>

namespace pneumo::control {

namespace {

std::string trim(const std::string& s) {
  std::size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

// The cells of one line with the column (1-based) where each starts.
std::vector<std::pair<std::string, std::uint32_t>> cells(std::string_view line) {
  std::vector<std::pair<std::string, std::uint32_t>> out;
  std::size_t start = 0;
  for (std::size_t k = 0; k <= line.size(); ++k) {
    if (k == line.size() || line[k] == ',') {
      std::string cell(line.substr(start, k - start));
      std::size_t lead = cell.find_first_not_of(" \t");
      out.push_back({trim(cell), static_cast<std::uint32_t>(
                                     start + (lead == std::string::npos ? 0 : lead) + 1)});
      start = k + 1;
    }
  }
  return out;
}

}  // namespace

Measurement readMeasurement(lang::SourceManager& sources, const std::string& path) {
  const lang::SourceFile* file = sources.load(path);
  Measurement m;
  m.path = path;
  bool header = true;
  for (std::uint32_t line = 1; line <= file->lineStarts.size(); ++line) {
    std::string_view text = file->lineText(line);
    std::string trimmed = trim(std::string(text));
    if (trimmed.empty() || trimmed[0] == '#') continue;
    auto row = cells(text);
    if (header) {
      if (row[0].first != "time") {
        throw lang::ModelError(
            {file, line, row[0].second},
            "the first column of a measurement must be 'time' (then one column per "
            "variable, named as in the model), not '" +
                row[0].first + "'");
      }
      for (std::size_t c = 1; c < row.size(); ++c) {
        if (row[c].first.empty())
          throw lang::ModelError({file, line, row[c].second}, "an empty column name");
        m.columns.push_back(row[c].first);
        m.columnLoc.push_back({file, line, row[c].second});
      }
      if (m.columns.empty())
        throw lang::ModelError({file, line, 1}, "no measured column after 'time'");
      m.values.assign(m.columns.size(), {});
      header = false;
      continue;
    }
    if (row.size() != m.columns.size() + 1) {
      throw lang::ModelError({file, line, 1}, "this row has " + std::to_string(row.size()) +
                                                  " cells, the header " +
                                                  std::to_string(m.columns.size() + 1));
    }
    std::vector<double> numbers;
    for (const auto& [cell, col] : row) {
      char* end = nullptr;
      double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !std::isfinite(v)) {
        throw lang::ModelError({file, line, col}, "'" + cell + "' is not a finite number");
      }
      numbers.push_back(v);
    }
    if (!m.time.empty() && !(numbers[0] > m.time.back())) {
      char text2[96];
      std::snprintf(text2, sizeof text2, "time is not increasing: %g after %g", numbers[0],
                    m.time.back());
      throw lang::ModelError({file, line, row[0].second},
                             std::string(text2) +
                                 " on the row before; sort the rows by time "
                                 "and remove repeated times");
    }
    m.time.push_back(numbers[0]);
    m.rowLoc.push_back({file, line, row[0].second});
    for (std::size_t c = 0; c < m.columns.size(); ++c) m.values[c].push_back(numbers[c + 1]);
  }
  if (header)
    throw lang::ModelError({file, 1, 1},
                           "an empty measurement: a header 'time,NAME,...' and rows of numbers");
  if (m.time.size() < 2)
    throw lang::ModelError({file, 1, 1}, "a measurement needs at least two rows");
  return m;
}

}  // namespace pneumo::control
