// Simulation and optimisation results as CSV, through an OutputFile: a file under its final
// name is complete; a run that stops early (or cannot write) keeps its rows in OUT.csv.part,
// ending with a line "# incomplete: ..." that says after which row and why.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <vector>

#include "engine/cli/output_file.h"

namespace pneumo {

// A CSV field as RFC 4180 has it: in double quotes (doubled inside) when it holds a comma, a
// double quote, CR or LF (a quoted identifier such as 'a,b'), else as it is.
std::string csvField(const std::string& text);

class CsvWriter {
 public:
  // path "-" writes to standard output. Throws OutputError when it cannot be opened.
  explicit CsvWriter(const std::string& path);

  void header(const std::vector<std::string>& names);
  // Throws OutputError when the rows cannot be written.
  void row(double time, std::span<const double> values);
  // Flush, sync and rename the temporary file to its final name. Throws OutputError.
  void commit();
  // Close and delete the temporary file (a run that produced no rows).
  void discard();
  // End an incomplete result with a last line "# incomplete: the run stopped after the row at
  // t = T: REASON" after the last whole row that could be kept, then close it as OUT.csv.part.
  // When the device is full, rows are dropped from the end until the line fits.
  void markIncomplete(const std::string& reason);
  // Where the rows are (OUT.csv.part once incomplete; "" for standard output, a FIFO or a device).
  std::string partialPath() const;
  // The last row's time (after markIncomplete: the last row kept), and the rows computed.
  double lastTime() const { return lastTime_; }
  long rows() const { return rows_; }
  // Whether markIncomplete wrote its line.
  bool noted() const { return noted_; }
  const OutputFile& file() const { return file_; }

 private:
  // Appends the shortest text that reads back as v to line_.
  void append(double v);

  OutputFile file_;
  double lastTime_ = 0.0;
  long rows_ = 0;
  bool noted_ = false;
  std::chrono::steady_clock::time_point lastFlush_;
  // The row being formatted, written with one call.
  std::string line_;
  // Where rows end in the file, with their times, about one per KiB over the last few hundred
  // KiB (more than the output buffer holds): where a file on a full device can be cut back to
  // a whole row.
  struct RowEnd {
    std::uint64_t offset;
    double time;
  };
  std::deque<RowEnd> rowEnds_;
};

}  // namespace pneumo
