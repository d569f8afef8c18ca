#include "engine/lang/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "engine/lang/diagnostics.h"

namespace pneumo::lang {

namespace {

const char* kindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// Closes the descriptor on every path out.
struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string readInputFile(const std::string& path, const std::string& what) {
  const std::string cannotOpen = "cannot open '" + path + "': ",
                    cannotRead = "cannot read '" + path + "': ";
  const auto notRegular = [&](mode_t mode) {
    return ModelError({}, cannotRead + "it is " + kindOf(mode) +
                              ", not a regular file; give the path of " + what);
  };
  // Look before opening: opening a FIFO for reading would wait for a writer.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw ModelError({}, cannotOpen + std::strerror(errno) + "; check the name of " + what);
  }
  if (!S_ISREG(st.st_mode)) throw notRegular(st.st_mode);
  // O_NONBLOCK: should the name have been replaced by a FIFO meanwhile, open does not wait.
  Descriptor file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (file.fd < 0) throw ModelError({}, cannotOpen + std::strerror(errno));
  if (::fstat(file.fd, &st) != 0) throw ModelError({}, cannotRead + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw notRegular(st.st_mode);
  const auto tooLarge = [&] {
    return ModelError({}, cannotRead + "it is larger than " +
                              std::to_string(kMaxInputFileBytes >> 20) +
                              " MiB, the most pneumo reads as " + what + "; check the file name");
  };
  if (static_cast<std::uint64_t>(st.st_size) > kMaxInputFileBytes) throw tooLarge();
  // Read to the end, never past the bound (the file may grow while it is read).
  std::string text;
  text.reserve(static_cast<std::size_t>(st.st_size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t got = ::read(file.fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw ModelError({}, cannotRead + std::strerror(errno));
    if (got == 0) break;
    text.append(buffer, static_cast<std::size_t>(got));
    if (text.size() > kMaxInputFileBytes) throw tooLarge();
  }
  return text;
}

}  // namespace pneumo::lang
