// pneumo::Error, and the engine's exceptions translated into it.
#include "pneumo/errors.h"

#include <exception>

#include "engine/api/model_impl.h"
#include "engine/sim/ida_solver.h"
#include "engine/sim/simulate.h"

namespace pneumo {

namespace {

std::string located(const std::string& file, int line, int column, const std::string& message) {
  if (file.empty()) return "error: " + message;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": error: " + message;
}

}  // namespace

Error::Error(ErrorKind kind, std::string message, std::string file, int line, int column,
             std::string instancePath, std::string formatted, std::vector<ErrorNote> notes,
             double time)
    : std::runtime_error(formatted.empty() ? located(file, line, column, message) : formatted),
      kind_(kind),
      message_(std::move(message)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      instancePath_(std::move(instancePath)),
      formatted_(what()),
      notes_(std::move(notes)),
      time_(time) {}

namespace api {

namespace {

bool startsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// The one instance path placed at loc, else "".
std::string instanceAt(const Places* places, const lang::SourceLoc& loc) {
  if (!places || !loc.valid()) return {};
  std::string found;
  for (const auto& [at, path] : *places) {
    if (at.file != loc.file || at.line != loc.line || at.col != loc.col || path == found) continue;
    if (!found.empty()) return {};
    found = path;
  }
  return found;
}

ErrorKind kindOf(Stage stage, const lang::ModelError& e) {
  if (stage == Stage::Parameter || startsWith(e.message(), "--set ")) return ErrorKind::Parameter;
  if (startsWith(e.message(), "cannot open ")) return ErrorKind::Io;
  // A run's errors without a place in the model are about its options (span, columns).
  if (stage == Stage::Run && !e.loc().valid()) return ErrorKind::Option;
  return ErrorKind::Model;
}

}  // namespace

Places placesOf(const flat::Model& model) {
  Places places;
  for (const flat::Variable& v : model.variables) {
    places.emplace_back(v.loc, v.name);
    if (v.bindingLoc.valid()) places.emplace_back(v.bindingLoc, v.name);
  }
  for (const flat::Equation& e : model.equations) {
    if (!e.origin.empty()) places.emplace_back(e.loc, e.origin);
  }
  return places;
}

void rethrowAsError(Stage stage, const Places* places, const std::string& instancePath) {
  try {
    throw;
  } catch (const Error&) {
    throw;
  } catch (const lang::ModelError& e) {
    std::vector<ErrorNote> notes;
    for (const lang::Note& n : e.notes()) {
      notes.push_back({n.loc.file ? n.loc.file->path : std::string(), static_cast<int>(n.loc.line),
                       static_cast<int>(n.loc.col), n.message});
    }
    const bool placed = e.loc().valid();
    std::string path = instancePath.empty() ? instanceAt(places, e.loc()) : instancePath;
    std::string formatted = e.format();
    while (!formatted.empty() && formatted.back() == '\n') formatted.pop_back();
    throw Error(kindOf(stage, e), e.message(), placed ? e.loc().file->path : std::string(),
                placed ? static_cast<int>(e.loc().line) : 0,
                placed ? static_cast<int>(e.loc().col) : 0, std::move(path), std::move(formatted),
                std::move(notes));
  } catch (const sim::Interrupted& e) {
    throw Error(ErrorKind::Stopped, e.what(), {}, 0, 0, instancePath, {}, {}, e.time());
  } catch (const sim::SolverError& e) {
    throw Error(ErrorKind::Solver, e.what(), {}, 0, 0, instancePath, {}, {}, e.time());
  } catch (const std::exception& e) {
    throw Error(ErrorKind::Internal, e.what(), {}, 0, 0, instancePath);
  } catch (...) {
    throw Error(ErrorKind::Internal, "an unknown exception", {}, 0, 0, instancePath);
  }
}

void rethrowAsError(Stage stage, const structure::CompiledModel& model,
                    const std::string& instancePath) {
  const Places places = placesOf(model.flat);
  rethrowAsError(stage, &places, instancePath);
}

void throwOptionError(const std::string& message) { throw Error(ErrorKind::Option, message); }

Diagnostic diagnosticAt(const lang::SourceLoc& loc, const std::string& kind,
                        const std::string& message) {
  Diagnostic d;
  if (loc.valid()) {
    d.file = loc.file->path;
    d.line = static_cast<int>(loc.line);
    d.column = static_cast<int>(loc.col);
  }
  d.message = message;
  d.formatted = lang::formatDiagnostic(loc, kind, message);
  return d;
}

}  // namespace api
}  // namespace pneumo
