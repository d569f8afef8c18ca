#include "engine/control/measurement.h"

#include <cstdio>

#include "engine/lang/csv_table.h"

namespace pneumo::control {

Measurement readMeasurement(lang::SourceManager& sources, const std::string& path) {
  const lang::SourceFile* file = sources.load(path);
  const lang::CsvTable table = lang::readCsvTable(*file, lang::CsvHeader::Required);
  Measurement m;
  m.path = path;
  if (table.header.empty())
    throw lang::ModelError({file, 1, 1},
                           "an empty measurement: a header 'time,NAME,...' and rows of numbers");
  const std::vector<lang::CsvCell>& header = table.header;
  if (header[0].text != "time") {
    throw lang::ModelError(header[0].loc,
                           "the first column of a measurement must be 'time' (then one column per "
                           "variable, named as in the model), not '" +
                               header[0].text + "'");
  }
  for (std::size_t c = 1; c < header.size(); ++c) {
    if (header[c].text.empty()) throw lang::ModelError(header[c].loc, "an empty column name");
    m.columns.push_back(header[c].text);
    m.columnLoc.push_back(header[c].loc);
  }
  if (m.columns.empty())
    throw lang::ModelError({file, header[0].loc.line, 1}, "no measured column after 'time'");
  m.values.assign(m.columns.size(), {});
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& numbers = table.rows[r];
    if (!m.time.empty() && !(numbers[0] > m.time.back())) {
      char text[96];
      std::snprintf(text, sizeof text, "time is not increasing: %g after %g", numbers[0],
                    m.time.back());
      throw lang::ModelError(table.rowLoc[r], std::string(text) +
                                                  " on the row before; sort the rows by time "
                                                  "and remove repeated times");
    }
    m.time.push_back(numbers[0]);
    m.rowLoc.push_back(table.rowLoc[r]);
    for (std::size_t c = 0; c < m.columns.size(); ++c) m.values[c].push_back(numbers[c + 1]);
  }
  if (m.time.size() < 2)
    throw lang::ModelError({file, 1, 1}, "a measurement needs at least two rows");
  return m;
}

}  // namespace pneumo::control
