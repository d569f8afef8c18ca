// Reference results in the Modelica Association's layout (as in MAP-LIB_ReferenceResults): one
// folder per example class, its path below the root spelling the class name
// (ROOT/Lib/Examples/Step holds Lib.Examples.Step), with Step.csv (a quoted header "time",
// then the signals; one row per output point, two rows at one time at an event) and
// comparisonSignals.txt ("time", then one signal name a line).
#pragma once

#include <string>
#include <vector>

#include "engine/lang/diagnostics.h"
#include "engine/regress/trajectory_comparison.h"

namespace pneumo::regress {

struct ReferenceFolder {
  std::string className;    // Lib.Examples.Step
  std::string folder;       // ROOT/Lib/Examples/Step
  std::string csvPath;      // ROOT/Lib/Examples/Step/Step.csv (need not exist yet)
  std::string signalsPath;  // ROOT/Lib/Examples/Step/comparisonSignals.txt
};

// Every folder under root that holds a comparisonSignals.txt, by class name. Throws
// lang::ModelError (without a location) when root is not a readable folder.
std::vector<ReferenceFolder> findReferenceFolders(const std::string& root);

// Whether a class name is selected by a pattern: a glob ('*' any characters, dots included;
// '?' one; [...] a set), or, without wildcards, the class itself or any class inside it
// ("Lib.Examples" selects Lib.Examples.Step).
bool classSelected(const std::string& className, const std::string& pattern);

// The signal names of comparisonSignals.txt, without its first line "time" (blank lines are
// skipped). Throws lang::ModelError at the line: no "time" first, a name twice, no signal.
std::vector<std::string> readComparisonSignals(lang::SourceManager& sources,
                                               const std::string& path);

// The time column and the given signals of a reference CSV, in the order given. Throws
// lang::ModelError at the cell or row: no "time" column first, a signal that is not a column,
// a cell that is not a number, time decreasing, fewer than two rows.
Trajectory readReferenceCsv(lang::SourceManager& sources, const std::string& path,
                            const std::vector<std::string>& signals);

}  // namespace pneumo::regress
