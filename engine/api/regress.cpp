// pneumo::runReferenceCase (pneumo/regress.h): one example class loaded from the library
// folders, simulated over its reference's span, at the reference's times, and compared with
// the criterion of engine/regress.
#include "pneumo/regress.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <set>

#include "engine/lang/diagnostics.h"
#include "engine/regress/reference_results.h"
#include "engine/regress/trajectory_comparison.h"
#include "pneumo/model.h"

namespace pneumo {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string firstLine(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  if (line.rfind("pneumo: ", 0) == 0) line.erase(0, 8);
  return line.empty() ? text : line;
}

// The reference's times once each (two rows at an event are one output time: pneumo writes
// its own rows at its events).
std::vector<double> distinctTimes(const std::vector<double>& time) {
  std::vector<double> out;
  for (double t : time) {
    if (out.empty() || t > out.back()) out.push_back(t);
  }
  return out;
}

regress::Trajectory trajectoryOf(const Table& table) {
  return {table.time, table.names, table.columns};
}

}  // namespace

std::vector<ReferenceCase> findReferenceCases(const std::string& referenceDir) {
  try {
    std::vector<ReferenceCase> cases;
    for (regress::ReferenceFolder& f : regress::findReferenceFolders(referenceDir)) {
      cases.push_back({std::move(f.className), std::move(f.folder), std::move(f.csvPath),
                       std::move(f.signalsPath)});
    }
    return cases;
  } catch (const lang::ModelError& e) {
    throw Error(ErrorKind::Io, e.message());
  }
}

bool classSelected(const std::string& className, const std::string& pattern) {
  return regress::classSelected(className, pattern);
}

CaseResult runReferenceCase(const ReferenceCase& referenceCase, const RegressOptions& options) {
  CaseResult out;
  // Outside the try: a lang::ModelError points into these files until it is formatted.
  lang::SourceManager sources;
  try {
    // The reference first: a broken reference is reported before any model is read.
    std::vector<std::string> signals =
        regress::readComparisonSignals(sources, referenceCase.signalsFile);
    std::error_code ec;
    const bool haveCsv = std::filesystem::exists(referenceCase.csv, ec);
    if (!haveCsv && !options.simulateOnly) {
      throw Error(ErrorKind::Io, referenceCase.csv +
                                     ": no reference result (pneumo regress --update writes "
                                     "pneumo's own there)");
    }
    regress::Trajectory reference;
    if (haveCsv || !options.simulateOnly)
      reference = regress::readReferenceCsv(sources, referenceCase.csv, signals);

    auto t0 = std::chrono::steady_clock::now();
    ModelOptions load;
    load.modelName = referenceCase.className;
    load.libraryPaths = options.libraryPaths;
    load.bundledLibrary = options.bundledLibrary;
    Model model = Model::fromFile("", load);
    std::set<std::string> known;
    for (const VariableInfo& v : model.variables()) known.insert(v.name);
    for (const std::string& s : signals) {
      if (!known.count(s)) {
        throw Error(ErrorKind::Model, "the comparison signal '" + s + "' (" +
                                          referenceCase.signalsFile + ") is not a variable of " +
                                          referenceCase.className);
      }
    }
    out.loadMs = msSince(t0);

    t0 = std::chrono::steady_clock::now();
    SimulationOptions run;
    run.variables = signals;
    if (!reference.time.empty()) run.outputTimes = distinctTimes(reference.time);
    out.result = model.simulate(run).table;
    out.simulateMs = msSince(t0);

    if (options.simulateOnly) {
      out.verdict = Verdict::Match;
      return out;
    }
    t0 = std::chrono::steady_clock::now();
    const regress::Comparison c = regress::compareTrajectories(trajectoryOf(out.result), reference);
    for (const regress::SignalComparison& s : c.signals) {
      out.signals.push_back(
          {s.name, s.share(), s.tolerance, s.worstTime, s.worstReference, s.worstValue});
    }
    out.worst = c.worst;
    out.window = c.window;
    out.verdict = c.matches() ? Verdict::Match : Verdict::Differs;
    out.compareMs = msSince(t0);
  } catch (const Error& e) {
    out.verdict = Verdict::Fails;
    out.error = firstLine(e.formatted());
  } catch (const lang::ModelError& e) {
    out.verdict = Verdict::Fails;
    out.error = firstLine(e.format());
  } catch (const std::exception& e) {
    out.verdict = Verdict::Fails;
    out.error = std::string("internal error: ") + e.what();
  }
  return out;
}

}  // namespace pneumo
