#include "engine/lang/diagnostics.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "engine/lang/input_file.h"

namespace pneumo::lang {

SourceFile::SourceFile(std::string p, std::string t) : path(std::move(p)), text(std::move(t)) {
  lineStarts.push_back(0);
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') lineStarts.push_back(i + 1);
  }
}

std::string_view SourceFile::lineText(std::uint32_t n) const {
  if (n == 0 || n > lineStarts.size()) return {};
  std::size_t begin = lineStarts[n - 1];
  std::size_t end = n < lineStarts.size() ? lineStarts[n] - 1 : text.size();
  if (end > begin && text[end - 1] == '\r') --end;
  return std::string_view(text).substr(begin, end - begin);
}

std::string SourceLoc::str() const {
  if (!valid()) return "<unknown>";
  return file->path + ":" + std::to_string(line) + ":" + std::to_string(col);
}

std::string formatDiagnostic(const SourceLoc& loc, std::string_view kind,
                             std::string_view message) {
  std::ostringstream out;
  if (loc.valid()) {
    out << loc.str() << ": ";
  } else {
    out << "pneumo: ";
  }
  out << kind << ": " << message << "\n";
  // Show the offending line with a caret under the column.
  if (loc.valid()) {
    std::string_view text = loc.file->lineText(loc.line);
    // A very long line is shown as a window around the column, marked with "...".
    constexpr std::uint32_t kWindow = 60;
    std::string clipped;
    std::uint32_t col = loc.col;
    if (text.size() > 3 * kWindow) {
      std::uint32_t from = col > kWindow ? col - kWindow : 1;
      std::size_t to = std::min<std::size_t>(text.size(), static_cast<std::size_t>(col) + kWindow);
      clipped = (from > 1 ? "..." : "") + std::string(text.substr(from - 1, to - (from - 1))) + (to < text.size() ? "..." : "");
      col = col - from + 1 + (from > 1 ? 3 : 0);
      text = clipped;
    }
    if (!text.empty()) {
      out << "  " << text << "\n  ";
      for (std::uint32_t i = 1; i < col && i <= text.size(); ++i) {
        out << (text[i - 1] == '\t' ? '\t' : ' ');
      }
      out << "^\n";
    }
  }
  return out.str();
}

ModelError::ModelError(SourceLoc loc, std::string message, std::vector<Note> notes)
    : std::runtime_error(loc.valid() ? loc.str() + ": error: " + message : message),
      loc_(loc),
      message_(std::move(message)),
      notes_(std::move(notes)) {}

std::string ModelError::format() const {
  std::string text = formatDiagnostic(loc_, "error", message_);
  for (const Note& note : notes_) text += formatDiagnostic(note.loc, "note", note.message);
  return text;
}

const SourceFile* SourceManager::load(const std::string& path) {
  std::string text = readInputFile(path, "a model file (.mo)");
  loaded_.push_back(path);
  return add(path, std::move(text));
}

const SourceFile* SourceManager::add(std::string path, std::string text) {
  files_.push_back(std::make_unique<SourceFile>(std::move(path), std::move(text)));
  return files_.back().get();
}

}  // namespace pneumo::lang
