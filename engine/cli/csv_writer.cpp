#include "engine/cli/csv_writer.h"

#include <charconv>
#include <cstring>

#include "engine/lang/diagnostics.h"

namespace pneumo {

CsvWriter::CsvWriter(std::string path) : path_(std::move(path)) {
  if (path_ == "-") {
    file_ = stdout;
    return;
  }
  partial_ = path_ + ".part";
  file_ = std::fopen(partial_.c_str(), "w");
  if (!file_) {
    throw lang::ModelError({}, "cannot write '" + partial_ + "': " + std::strerror(errno) +
                                   "; check that the folder exists and is writable, or choose another -o");
  }
  // Rows go out in 256 KiB writes (flushed at least every 0.1 s, see row()).
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 18);
  lastFlush_ = std::chrono::steady_clock::now();
}

CsvWriter::~CsvWriter() {
  if (file_ && file_ != stdout) std::fclose(file_);
}

void CsvWriter::header(const std::vector<std::string>& names) {
  std::fputs("time", file_);
  for (const std::string& n : names) {
    std::fputc(',', file_);
    std::fputs(n.c_str(), file_);
  }
  std::fputc('\n', file_);
}

void CsvWriter::append(double v) {
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  line_.insert(line_.end(), buffer, end);
}

void CsvWriter::row(double time, const std::vector<double>& values) {
  line_.clear();
  append(time);
  for (double v : values) {
    line_.push_back(',');
    append(v);
  }
  line_.push_back('\n');
  std::fwrite(line_.data(), 1, line_.size(), file_);
  lastTime_ = time;
  ++rows_;
  // Stream: a stopped run keeps what it had, flushed at least every 0.1 s (the clock is read
  // every 16 rows).
  if (rows_ % 16 != 0) return;
  auto now = std::chrono::steady_clock::now();
  if (now - lastFlush_ > std::chrono::milliseconds(100)) {
    std::fflush(file_);
    lastFlush_ = now;
  }
}

void CsvWriter::commit() {
  std::fflush(file_);
  if (file_ == stdout || committed_) return;
  std::fclose(file_);
  file_ = nullptr;
  if (std::rename(partial_.c_str(), path_.c_str()) != 0) {
    throw lang::ModelError({}, "cannot rename '" + partial_ + "' to '" + path_ + "': " + std::strerror(errno));
  }
  committed_ = true;
}

void CsvWriter::markIncomplete(const std::string& note) {
  if (committed_ || !file_) return;
  std::string line = "# incomplete: " + note;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  std::fputs(line.c_str(), file_);
  std::fputc('\n', file_);
  std::fflush(file_);
  if (file_ == stdout) return;
  std::fclose(file_);
  file_ = nullptr;
}

void CsvWriter::discard() {
  if (file_ == stdout || committed_ || !file_) return;
  std::fclose(file_);
  file_ = nullptr;
  std::remove(partial_.c_str());
}

}  // namespace pneumo
