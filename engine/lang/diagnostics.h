// Source files, locations and the error type every stage reports with.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pneumo::lang {

// One loaded source text with its line table.
struct SourceFile {
  std::string path;
  std::string text;
  std::vector<std::size_t> lineStarts;

  SourceFile(std::string path, std::string text);
  // Text of 1-based line n without its newline.
  std::string_view lineText(std::uint32_t n) const;
};

// A position in a source file (1-based line and column).
struct SourceLoc {
  const SourceFile* file = nullptr;
  std::uint32_t line = 0;
  std::uint32_t col = 0;

  bool valid() const { return file != nullptr && line > 0; }
  // "file:line:col" (or "<unknown>").
  std::string str() const;
};

// A secondary location attached to an error ("note: declared here").
struct Note {
  SourceLoc loc;
  std::string message;
};

// A model or input error: exit code 1, printed as file:line:col: error: message.
class ModelError : public std::runtime_error {
 public:
  ModelError(SourceLoc loc, std::string message, std::vector<Note> notes = {});

  const SourceLoc& loc() const { return loc_; }
  const std::string& message() const { return message_; }
  const std::vector<Note>& notes() const { return notes_; }
  // The full text: location, message, the source line with a caret, and notes.
  std::string format() const;

 private:
  SourceLoc loc_;
  std::string message_;
  std::vector<Note> notes_;
};

// "file:line:col: <kind>: message" plus the source line and a caret.
std::string formatDiagnostic(const SourceLoc& loc, std::string_view kind,
                             std::string_view message);

// Owns every source file loaded in one compilation, so locations stay valid.
class SourceManager {
 public:
  // Read a file from disk (readInputFile: a regular file of bounded size); throws ModelError
  // (without location) when it cannot be read.
  const SourceFile* load(const std::string& path);
  // Every file read from disk so far (the model and the library classes it uses).
  const std::vector<std::string>& loadedPaths() const { return loaded_; }
  // Register in-memory text under a virtual file name.
  const SourceFile* add(std::string path, std::string text);

 private:
  std::vector<std::unique_ptr<SourceFile>> files_;
  std::vector<std::string> loaded_;
};

}  // namespace pneumo::lang
