#include "engine/cli/csv_writer.h"

#include <charconv>
#include <cstdio>

namespace pneumo {

namespace {

// The row ends kept for cutting a file back: one per KiB, over the output buffer and 64 KiB more.
constexpr std::uint64_t kRowEndSpacing = 1024;
constexpr std::uint64_t kRowEndsReach = OutputFile::kBufferBytes + (1 << 16);

}  // namespace

std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted(1, '"');
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  quoted += '"';
  return quoted;
}

CsvWriter::CsvWriter(const std::string& path) : file_(path) {
  lastFlush_ = std::chrono::steady_clock::now();
}

void CsvWriter::header(const std::vector<std::string>& names) {
  line_ = "time";
  for (const std::string& n : names) {
    line_ += ',';
    line_.append(csvField(n));
  }
  line_ += '\n';
  file_.write(line_);
}

void CsvWriter::append(double v) {
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  line_.append(buffer, end);
}

void CsvWriter::row(double time, std::span<const double> values) {
  line_.clear();
  append(time);
  for (double v : values) {
    line_ += ',';
    append(v);
  }
  line_ += '\n';
  file_.write(line_);
  lastTime_ = time;
  ++rows_;
  // A row end per KiB, back to a little more than the output buffer holds (so a whole row
  // the system has accepted is among them).
  const RowEnd end{file_.queued(), time};
  if (rowEnds_.empty() || end.offset - rowEnds_.back().offset >= kRowEndSpacing) {
    rowEnds_.push_back(end);
    while (rowEnds_.front().offset + kRowEndsReach < end.offset) rowEnds_.pop_front();
  }
  // Stream: a stopped run keeps what it had, flushed at least every 0.1 s (the clock is read
  // every 16 rows).
  if (rows_ % 16 != 0) return;
  auto now = std::chrono::steady_clock::now();
  if (now - lastFlush_ > std::chrono::milliseconds(100)) {
    file_.flush();
    lastFlush_ = now;
  }
}

void CsvWriter::commit() { file_.commit(); }

void CsvWriter::markIncomplete(const std::string& reason) {
  std::string why = reason;
  for (char& c : why) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  const auto line = [&](double time) {
    char when[80];
    std::snprintf(when, sizeof when,
                  "# incomplete: the run stopped after the row at t = %g: ", time);
    std::string text(when);
    text.append(why);
    text += '\n';
    return text;
  };
  if (!file_.failed()) {
    try {
      file_.flush();
    } catch (const OutputError&) {
    }
  }
  if (!file_.failed() && file_.endIncomplete(file_.queued(), line(lastTime_))) {
    noted_ = true;
    file_.closeIncomplete();
    return;
  }
  if (file_.kind() != OutputFile::Kind::Replaced) {
    file_.closeIncomplete();
    return;
  }
  // The device is full (or failed): cut back to a whole row that was written, newest first,
  // each try one block (4 KiB) further back, until the line fits.
  const std::uint64_t written = file_.written();
  std::uint64_t lastTried = UINT64_MAX;
  bool kept = false;
  RowEnd newestKept{0, 0.0};
  for (auto it = rowEnds_.rbegin(); it != rowEnds_.rend(); ++it) {
    const RowEnd& end = *it;
    if (end.offset > written || (lastTried != UINT64_MAX && lastTried - end.offset < 4096))
      continue;
    lastTried = end.offset;
    if (file_.endIncomplete(end.offset, line(end.time))) {
      lastTime_ = end.time;
      noted_ = kept = true;
      break;
    }
    if (!kept) newestKept = end;
    kept = true;
  }
  if (kept && !noted_) {
    // No room for the line anywhere: the file ends at the newest whole row that was written.
    file_.endIncomplete(newestKept.offset, "");
    lastTime_ = newestKept.time;
  }
  if (!kept) {
    // Not one row reached the file: nothing worth keeping.
    file_.discard();
    rows_ = 0;
    return;
  }
  file_.closeIncomplete();
}

void CsvWriter::discard() { file_.discard(); }

std::string CsvWriter::partialPath() const {
  return file_.kind() == OutputFile::Kind::Replaced ? file_.where() : std::string();
}

}  // namespace pneumo
