// pneumo's public C++ API: the one exception type every call throws.
//
// Every failure of the API (a model that does not parse, flatten or balance, a bad parameter
// value, a solver that gives up, an option out of range) is a pneumo::Error. It carries what
// the command line prints as `file:line:col: error: message`, as separate fields.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace pneumo {

// What kind of failure an Error is.
enum class ErrorKind {
  Model,      // the model text: syntax, semantics, structure (balance, singularity, index)
  Parameter,  // a parameter name or value (unknown name, outside min/max, not settable)
  Solver,     // the simulation or optimisation failed (IDA, initialisation, Ipopt)
  Option,     // an option out of range (a negative interval, an unknown column, ...)
  Io,         // a file could not be read or written
  Stopped,    // a row callback asked the run to stop
  Internal,   // anything else (a bug in pneumo: please report it)
};

// A secondary location attached to an error ("note: declared here").
struct ErrorNote {
  std::string file;
  int line = 0, column = 0;
  std::string message;
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string message, std::string file = {}, int line = 0, int column = 0,
        std::string instancePath = {}, std::string formatted = {},
        std::vector<ErrorNote> notes = {}, double time = 0.0);

  ErrorKind kind() const { return kind_; }
  // The message alone (no location), e.g. "unknown class 'Pneumo.Chambers.Volum'".
  const std::string& message() const { return message_; }
  // Where the error is in the model text; file() is empty (and line() 0) when it has no place
  // there (an option, a solver failure away from any equation). For a model loaded from a
  // string, file() is the name given to Model::fromString.
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  // The component or variable the error is about ("part", "v.k"), when pneumo knows it: the
  // name a call was given (setParameter, parameter), else the one instance whose declaration,
  // binding or equation is at the error's location. Empty when several instances of a class
  // share that place, for errors about the model as a whole, and for errors the flattener
  // reports while instantiating (it does not record the instance yet; the message names the
  // class or the modifier).
  const std::string& instancePath() const { return instancePath_; }
  // Secondary locations (the other declaration of a duplicate, ...).
  const std::vector<ErrorNote>& notes() const { return notes_; }
  // For ErrorKind::Solver and Stopped: the simulation time reached.
  double time() const { return time_; }
  // The text the command line prints: "file:line:col: error: message", the source line with
  // a caret, and the notes. what() returns the same text.
  const std::string& formatted() const { return formatted_; }

 private:
  ErrorKind kind_;
  std::string message_, file_;
  int line_, column_;
  std::string instancePath_, formatted_;
  std::vector<ErrorNote> notes_;
  double time_;
};

}  // namespace pneumo
