// A result file (simulate -o, optimize -o): written so that a file under its final name is
// always complete. A regular file (or a new name) is written to a temporary file of its own
// beside it, TARGET.part.XXXXXX (created exclusively, so concurrent runs never share one),
// synced and renamed to TARGET when complete, or to TARGET.part when the run stops early.
// Standard output, a FIFO or a device (/dev/null) is written through; a symbolic link is
// followed to its target. Every write, sync and close is checked: a failure throws
// OutputError naming the file and the reason.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pneumo {

// Writing a result failed (a full disk, an I/O error): the message names the file and why.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Why path cannot be an output file ("" when it can): empty, a folder (or a name ending in
// '/'), a socket, or the same file (device and inode, through links) as one of inputs.
std::string outputTargetProblem(const std::string& path, const std::vector<std::string>& inputs);

// path with its symbolic links followed (up to 40), also when the last one dangles.
std::string followLinks(const std::string& path);

class OutputFile {
 public:
  enum class Kind { StandardOutput, WriteThrough, Replaced };
  // Bytes go out in writes of this size (the CSV writer also flushes at least every 0.1 s).
  static constexpr std::size_t kBufferBytes = 1 << 18;

  // path "-" is standard output. Throws OutputError when it cannot be opened.
  explicit OutputFile(const std::string& path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  Kind kind() const { return kind_; }
  // Buffered; throws OutputError (and the file is failed()) when the system refuses it.
  void write(std::string_view data);
  void flush();
  // Bytes the system has accepted, and bytes given to write().
  std::uint64_t written() const { return written_; }
  std::uint64_t queued() const { return written_ + buffer_.size(); }
  bool failed() const { return failed_; }

  // Flush, sync, close and rename to the target. Throws OutputError.
  void commit();
  // An incomplete result: keep the first keep bytes (a regular file is truncated there), then
  // add tail. False when tail could not be written (the file keeps its first keep bytes).
  bool endIncomplete(std::uint64_t keep, std::string_view tail);
  // Close an incomplete result and give it its name TARGET.part (where() tells).
  void closeIncomplete();
  // Close and remove the temporary file (nothing worth keeping).
  void discard();
  // Where the bytes are now: the temporary file, TARGET.part once closed incomplete, the target
  // itself when written through, "" for standard output.
  const std::string& where() const { return where_; }
  // The name for messages: the -o path, or "standard output".
  std::string displayName() const;

 private:
  [[noreturn]] void fail(const std::string& action, int error);
  void writeAll(const char* data, std::size_t size);

  std::string path_;    // as given
  std::string target_;  // with links followed
  std::string where_;
  Kind kind_ = Kind::Replaced;
  int fd_ = -1;
  std::string buffer_;
  std::uint64_t written_ = 0;
  bool failed_ = false, committed_ = false;
};

}  // namespace pneumo
