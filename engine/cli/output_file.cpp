#include "engine/cli/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace pneumo {

namespace {

constexpr int kMaxLinks = 40;

std::string folderOf(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// Sync a folder after a rename in it, so the new name survives a crash (best effort).
void syncFolder(const std::string& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// The permissions a new file gets (0666 less the umask), for the temporary file mkstemp
// creates with 0600.
mode_t newFileMode() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

}  // namespace

std::string followLinks(const std::string& path) {
  std::string p = path;
  for (int depth = 0; depth < kMaxLinks; ++depth) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    std::vector<char> link(static_cast<std::size_t>(st.st_size > 0 ? st.st_size : 255) + 1);
    const ssize_t n = ::readlink(p.c_str(), link.data(), link.size());
    if (n < 0) return p;
    const std::string to(link.data(), static_cast<std::size_t>(n));
    p = to[0] == '/' || p.find('/') == std::string::npos ? to : folderOf(p) + "/" + to;
  }
  return p;
}

std::string outputTargetProblem(const std::string& path, const std::vector<std::string>& inputs) {
  if (path.empty()) return "-o needs a file name, got ''";
  if (path == "-") return "";
  const std::string target = followLinks(path);
  struct stat st {};
  const bool exists = ::stat(target.c_str(), &st) == 0;
  if ((exists && S_ISDIR(st.st_mode)) || path.back() == '/') {
    return "-o '" + path + "' is a folder: name a file in it, e.g. -o " + path +
           (path.back() == '/' ? "" : "/") + "result.csv";
  }
  if (exists && S_ISSOCK(st.st_mode)) return "-o '" + path + "' is a socket: name a file";
  if (!exists) return "";
  for (const std::string& input : inputs) {
    struct stat in {};
    if (::stat(input.c_str(), &in) == 0 && in.st_dev == st.st_dev && in.st_ino == st.st_ino) {
      return "-o '" + path + "' is the input file '" + input +
             "': writing the result would destroy it; choose another name";
    }
  }
  return "";
}

OutputFile::OutputFile(const std::string& path) : path_(path) {
  if (path_ == "-") {
    kind_ = Kind::StandardOutput;
    std::fflush(stdout);
    fd_ = STDOUT_FILENO;
    return;
  }
  target_ = followLinks(path_);
  struct stat st {};
  if (::stat(target_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    // A FIFO or a device is written to, never replaced (replacing /dev/null would be a disaster).
    kind_ = Kind::WriteThrough;
    fd_ = ::open(target_.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    if (fd_ < 0) {
      throw OutputError("cannot write '" + path_ + "': " + std::strerror(errno) +
                        "; choose another -o");
    }
    where_ = path_;
    return;
  }
  std::string name = target_ + ".part.XXXXXX";
  fd_ = ::mkstemp(name.data());
  if (fd_ < 0) {
    throw OutputError("cannot write '" + target_ + ".part.XXXXXX': " + std::strerror(errno) +
                      "; check that the folder exists and is writable, or choose another -o");
  }
  ::fchmod(fd_, newFileMode());
  where_ = name;
}

OutputFile::~OutputFile() {
  if (fd_ >= 0 && kind_ != Kind::StandardOutput) ::close(fd_);
}

std::string OutputFile::displayName() const {
  return kind_ == Kind::StandardOutput ? "standard output" : "'" + path_ + "'";
}

void OutputFile::fail(const std::string& action, int error) {
  failed_ = true;
  throw OutputError("cannot " + action + " " + displayName() + ": " + std::strerror(error));
}

void OutputFile::writeAll(const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write", n < 0 ? errno : ENOSPC);
    written_ += static_cast<std::uint64_t>(n);
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void OutputFile::write(std::string_view data) {
  if (failed_) fail("write", EIO);
  if (buffer_.size() + data.size() > kBufferBytes) flush();
  if (data.size() >= kBufferBytes) {
    writeAll(data.data(), data.size());
    return;
  }
  if (buffer_.capacity() < kBufferBytes) buffer_.reserve(kBufferBytes);
  buffer_.append(data);
}

void OutputFile::flush() {
  if (failed_) fail("write", EIO);
  if (buffer_.empty()) return;
  // What the system took is counted in written_; the rest stays unwritten.
  std::string pending;
  pending.swap(buffer_);
  writeAll(pending.data(), pending.size());
  pending.clear();
  buffer_.swap(pending);
}

void OutputFile::commit() {
  flush();
  if (kind_ == Kind::StandardOutput) return;
  // On disk before the name says complete; a device or FIFO has nothing to sync.
  if (kind_ == Kind::Replaced && ::fsync(fd_) != 0) fail("write", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("write", errno);
  if (kind_ == Kind::WriteThrough) return;
  if (std::rename(where_.c_str(), target_.c_str()) != 0) {
    failed_ = true;
    throw OutputError("cannot rename '" + where_ + "' to '" + target_ +
                      "': " + std::strerror(errno));
  }
  where_ = target_;
  committed_ = true;
  syncFolder(folderOf(target_));
}

bool OutputFile::endIncomplete(std::uint64_t keep, std::string_view tail) {
  if (committed_) return false;
  if (kind_ != Kind::Replaced) {
    // Nothing can be taken back from a stream: add the line once, after what went out.
    buffer_.clear();
    if (failed_) return false;
    try {
      writeAll(tail.data(), tail.size());
      return true;
    } catch (const OutputError&) {
      return false;
    }
  }
  buffer_.clear();
  if (fd_ < 0) fd_ = ::open(where_.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd_ < 0 || ::ftruncate(fd_, static_cast<off_t>(keep)) != 0) return false;
  written_ = keep;
  std::size_t done = 0;
  while (done < tail.size()) {
    const ssize_t n =
        ::pwrite(fd_, tail.data() + done, tail.size() - done, static_cast<off_t>(keep + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // No room for the line: the file ends at a whole row.
      if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0) return false;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  written_ = keep + tail.size();
  return ::fsync(fd_) == 0;
}

void OutputFile::closeIncomplete() {
  if (committed_ || kind_ == Kind::StandardOutput) return;
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (kind_ == Kind::WriteThrough) return;
  // TARGET.part, as documented (it replaces the rows of an earlier stopped run).
  const std::string part = target_ + ".part";
  if (std::rename(where_.c_str(), part.c_str()) == 0) {
    where_ = part;
    syncFolder(folderOf(part));
  }
}

void OutputFile::discard() {
  if (committed_ || kind_ == Kind::StandardOutput) return;
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (kind_ == Kind::Replaced) std::remove(where_.c_str());
  where_.clear();
}

}  // namespace pneumo
