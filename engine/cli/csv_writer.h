// CSV output written to a temporary name and renamed only when complete.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/sim/simulate.h"

namespace pneumo {

class CsvWriter : public sim::RowSink {
 public:
  // path "-" writes to standard output.
  explicit CsvWriter(std::string path);
  ~CsvWriter() override;

  void header(const std::vector<std::string>& names) override;
  void row(double time, const std::vector<double>& values) override;
  // Flush and rename the temporary file to its final name.
  void commit();
  // Close and delete the temporary file (a run that produced no rows).
  void discard();
  // End an incomplete result: a last line "# incomplete: NOTE" (one line) after the rows,
  // then close; the file keeps its temporary name (standard output gets the line too).
  void markIncomplete(const std::string& note);
  // Where the rows are while the run is incomplete.
  const std::string& partialPath() const { return partial_; }
  double lastTime() const { return lastTime_; }
  long rows() const { return rows_; }

 private:
  // Appends the shortest text that reads back as v to line_.
  void append(double v);

  std::string path_, partial_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
  double lastTime_ = 0.0;
  long rows_ = 0;
  std::chrono::steady_clock::time_point lastFlush_;
  // The row being formatted, written with one call.
  std::vector<char> line_;
};

}  // namespace pneumo
