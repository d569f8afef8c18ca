// pneumo's public C++ API: a library's examples against reference results (`pneumo regress`).
//
// The references are laid out as the Modelica Association's MAP-LIB_ReferenceResults: one
// folder per example class below a root, its path spelling the class name
// (REF/Lib/Examples/Step for Lib.Examples.Step), holding Step.csv ("time" and the signals, one
// row per point, two at one time at an event) and comparisonSignals.txt ("time", then one
// signal name a line).
//
//   for (const pneumo::ReferenceCase& c : pneumo::findReferenceCases("REF")) {
//     pneumo::CaseResult r = pneumo::runReferenceCase(c, {.libraryPaths = {"LIB"}});
//     if (r.verdict != pneumo::Verdict::Match) ...
//   }
//
// The criterion (docs/regress.md): at every reference point (t, r) of a comparison signal,
// pneumo's trajectory takes a value within 0.2 % of max(range of the signal, a tenth of its
// largest magnitude) of r somewhere in t +- 0.1 % of the time span, at 99 % of the points or
// more.
#pragma once

#include <string>
#include <vector>

#include "pneumo/simulation.h"

namespace pneumo {

// One example with a reference folder.
struct ReferenceCase {
  std::string className;    // Lib.Examples.Step
  std::string folder;       // REF/Lib/Examples/Step
  std::string csv;          // REF/Lib/Examples/Step/Step.csv (absent before a first --update)
  std::string signalsFile;  // REF/Lib/Examples/Step/comparisonSignals.txt
};

// Every folder under referenceDir holding a comparisonSignals.txt, sorted by class name.
// Throws pneumo::Error (ErrorKind::Io) when referenceDir is not a readable folder.
std::vector<ReferenceCase> findReferenceCases(const std::string& referenceDir);

// Whether className is selected by pattern (`--only`): a glob ('*' any characters, dots
// included, '?', [...]) on the full name, or without wildcards the class itself and every
// class inside it ("Lib.Examples" selects Lib.Examples.Step).
bool classSelected(const std::string& className, const std::string& pattern);

enum class Verdict {
  Match,    // every comparison signal meets the criterion
  Differs,  // one or more do not
  Fails,    // the reference could not be read, or the example not loaded or simulated
};

// One comparison signal against its reference.
struct SignalDeviation {
  std::string signal;
  double share = 1;      // the share of reference points matched (0 to 1)
  double tolerance = 0;  // the value tolerance
  // The point farthest from pneumo's values: its time, the reference value, pneumo's closest
  // value within the time window there.
  double time = 0, reference = 0, value = 0;
};

struct RegressOptions {
  // Where the example classes are found (LIBDIR and -L): package folders (Name/package.mo)
  // or Name.mo files, as for --model NAME.
  std::vector<std::string> libraryPaths{};
  bool bundledLibrary = true;
  // Simulate without comparing (`--update`): over the reference's span at its times when a
  // CSV is there, else over the experiment annotation's span at its interval; the verdict is
  // then Match unless the run fails.
  bool simulateOnly = false;
};

struct CaseResult {
  Verdict verdict = Verdict::Fails;
  // Fails: the first error, one line ("file:line:col: error: message" when it has a place).
  std::string error;
  // Every comparison signal, and the one to report (lowest share, then the largest miss).
  std::vector<SignalDeviation> signals;
  int worst = -1;
  double window = 0;  // the time window's half-width, in seconds
  // pneumo's run: the comparison signals at the reference's times and at every event (left
  // and right limits).
  Table result;
  // Loading and compiling the class, simulating, comparing (milliseconds).
  double loadMs = 0, simulateMs = 0, compareMs = 0;
};

// Loads the case's class, simulates it over the reference's span with its experiment's
// tolerance and compares its comparison signals. Never throws: a failure is Verdict::Fails.
CaseResult runReferenceCase(const ReferenceCase& referenceCase, const RegressOptions& options);

}  // namespace pneumo
