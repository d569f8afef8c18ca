// Reading an input file (a model, a library class, a --guess or table CSV) with a bound:
// what is not a regular file of reasonable size is refused before it is read.
#pragma once

#include <cstdint>
#include <string>

namespace pneumo::lang {

// Input files above this size are refused (the largest bundled model is a few hundred KiB).
constexpr std::uint64_t kMaxInputFileBytes = 64ull << 20;

// The whole text of path. Throws ModelError (without location) naming the file, what it
// should be (what, e.g. "a model file") and the fix when it cannot be opened, is not a regular file
// (a device such as /dev/zero, a FIFO, a folder) or is larger than kMaxInputFileBytes. A FIFO is
// never opened for reading, so it cannot block.
std::string readInputFile(const std::string& path, const std::string& what);

}  // namespace pneumo::lang
