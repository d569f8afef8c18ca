// The symbolic Jacobian dF/dy + cj dF/dy' of every model the repository ships, against
// central finite differences of the residual (testing::checkJacobian).
//
// The .mo files are found when the test runs: every file under examples/ and models/,
// recursively. Each top-level, non-partial model, block or class in a file is compiled with
// the parameter values of the file; consistent points come from a simulation over the
// experiment's time span (the initial point after IDA's consistent initialisation and four
// points along the way, state events followed), and random points perturb them (y by up to
// 10 % of each unknown's nominal value, y' by up to its own size or the nominal). Every point
// is checked for several cj.
//
// Skipped, and printed as such:
//  - files without a top-level model (packages of components);
//  - files that are deliberately invalid: they contain the marker kInvalidMarker on a line
//    that also says why, e.g. "// pneumo-test: invalid model (two volumes without orifice)".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/parser.h"
#include "engine/sim/ida_solver.h"
#include "engine/sim/initialization.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/jacobian_check.h"

namespace pneumo {
namespace {

namespace fs = std::filesystem;

// Largest accepted |J - FD| / max(1, |J|, |FD|).
constexpr double kMaxError = 1e-5;
// Random points per model (on top of the consistent ones).
constexpr int kRandomPoints = 8;
// Jacobian factors: the plain dF/dy, and the range IDA uses (alpha/h).
constexpr double kCjValues[] = {0.0, 1.0, 1e3, 1e6};
// Marker of a deliberately invalid model file.
constexpr const char* kInvalidMarker = "pneumo-test: invalid model";

// Every .mo file under the folders, sorted.
std::vector<fs::path> modelFiles() {
  std::vector<fs::path> files;
  for (const char* folder : {"examples", "models"}) {
    fs::path root = fs::path(PNEUMO_SOURCE_DIR) / folder;
    if (!fs::is_directory(root)) continue;
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(root)) {
      if (entry.is_regular_file() && entry.path().extension() == ".mo") {
        files.push_back(entry.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string relativeName(const fs::path& file) {
  return fs::relative(file, fs::path(PNEUMO_SOURCE_DIR)).generic_string();
}

std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The line holding the invalid-model marker, or "".
std::string invalidMarkerLine(const std::string& text) {
  std::size_t at = text.find(kInvalidMarker);
  if (at == std::string::npos) return "";
  std::size_t begin = text.rfind('\n', at);
  begin = begin == std::string::npos ? 0 : begin + 1;
  std::size_t end = text.find('\n', at);
  return text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

// Top-level classes of a file that can be simulated.
std::vector<std::string> simulatableClasses(const lang::StoredDefinition& def) {
  std::vector<std::string> names;
  for (const lang::ClassPtr& cls : def.classes) {
    bool kind = cls->restriction == lang::Restriction::Model ||
                cls->restriction == lang::Restriction::Block ||
                cls->restriction == lang::Restriction::Class;
    if (kind && !cls->partial && !cls->isShort && !cls->isEnumeration) names.push_back(cls->name);
  }
  return names;
}

struct Point {
  double t = 0.0;
  std::vector<double> y, yp;
  std::string what;
};

// Uniform in [-1, 1) from the raw generator output (portable across standard libraries).
double symmetric(std::mt19937& rng) {
  return 2.0 * (static_cast<double>(rng()) + 0.5) / 4294967296.0 - 1.0;
}

std::uint32_t seedOf(const std::string& name) {
  std::uint32_t h = 2166136261u;  // FNV-1a: the same seed on every run and platform
  for (unsigned char c : name) h = (h ^ c) * 16777619u;
  return h;
}

struct ModelSummary {
  int size = 0;
  int points = 0;
  double maxError = 0.0;
};

// Checks one model of one file; failures name the file, model, point, cj and entry.
// The sources belong to the caller, so that a compile error's location outlives the call.
ModelSummary checkModel(lang::SourceManager& sources, const fs::path& file,
                        const std::string& modelName) {
  ModelSummary summary;
  const std::string label = relativeName(file) + " (" + modelName + ")";
  LoadOptions options;
  options.modelName = modelName;
  structure::CompiledModel model = structure::compileStructure(flattenFile(sources, file.string(), options));
  sim::DaeRun dae(model, sim::parameterValues(model, {}));
  const int n = dae.size();
  summary.size = n;
  if (n == 0) return summary;

  // Consistent points along a simulation of the experiment's span.
  const double t0 = model.flat.experiment.startTime.value_or(0.0);
  const double stop = model.flat.experiment.stopTime.value_or(t0 + 1.0);
  sim::IdaOptions ida;
  ida.rtol = 1e-6;
  ida.atolPerVariable = dae.absoluteTolerances(1e-6);
  // Consistent initial values as a simulation finds them (engine/sim/initialization.h).
  sim::InitOptions init;
  init.time = t0;
  // Event relations as they stand at the start values, as a simulation holds them.
  std::vector<double>& relations = dae.relationBank();
  const std::vector<double> y0 = dae.initialY(), yp0(y0.size(), 0.0);
  if (!relations.empty())
    dae.eval(model.events.relationTape, t0, y0.data(), yp0.data(), relations.data());
  init.eventBanks = {dae.preBank().data(), relations.data(), dae.sampleBank().data()};
  sim::InitResult start = sim::initialize(model, dae.discreteState(), init);
  sim::IdaSolver solver(dae, t0, start.y, start.yp, ida);
  // After a root, the relations take their values there, the crossed ones the side they
  // crossed to, and the integration restarts: the points stay on the model's trajectory.
  auto crossRoots = [&]() {
    std::vector<double> literal(relations.size());
    dae.eval(model.events.relationTape, solver.time(), solver.y().data(), solver.yp().data(),
             literal.data());
    for (int k : model.events.crossingRelations)
      relations[static_cast<std::size_t>(k)] = literal[static_cast<std::size_t>(k)];
    const std::vector<int>& found = solver.rootsFound();
    for (std::size_t r = 0; r < found.size(); ++r) {
      if (found[r] == 0) continue;
      const std::size_t k = static_cast<std::size_t>(model.events.crossingRelations[r]);
      const sym::Op op = model.flat.relations[k].op;
      const bool rising = found[r] > 0;
      relations[k] = (op == sym::Op::Gt || op == sym::Op::Ge) == rising ? 1.0 : 0.0;
    }
    std::vector<double> y(solver.y().begin(), solver.y().end()),
        yp(solver.yp().begin(), solver.yp().end());
    solver.reinit(solver.time(), y, yp);
    solver.calcConsistentInitialConditions(stop);
  };
  std::vector<Point> points;
  auto take = [&](const std::string& what) {
    points.push_back({solver.time(),
                      {solver.y().begin(), solver.y().end()},
                      {solver.yp().begin(), solver.yp().end()},
                      what});
  };
  take("consistent initial point");
  // Crossings are followed (crossRoots); time events, samples and when-clauses are not, so a
  // model with those may leave its true trajectory: points are taken while the integration
  // succeeds.
  for (int k = 1; k <= 4; ++k) {
    const double target = t0 + (stop - t0) * k / 4.0;
    try {
      for (int roots = 0; solver.advanceTo(target) && roots < 10000; ++roots) crossRoots();
    } catch (const sim::SolverError&) {
      break;
    }
    take("trajectory point at t = " + std::to_string(solver.time()));
  }

  // Random perturbations of those points.
  const std::vector<double> nominal = dae.absoluteTolerances(1.0);
  std::mt19937 rng(seedOf(label));
  const std::size_t consistent = points.size();
  for (int r = 0; r < kRandomPoints; ++r) {
    Point p = points[static_cast<std::size_t>(r) % consistent];
    for (int i = 0; i < n; ++i) {
      p.y[i] += 0.1 * nominal[i] * symmetric(rng);
      p.yp[i] += std::max(std::abs(p.yp[i]), nominal[i]) * symmetric(rng);
    }
    p.what = "random point " + std::to_string(r) + " (perturbed " + p.what + ")";
    points.push_back(std::move(p));
  }

  for (const Point& p : points) {
    std::vector<double> r(n);
    dae.residual(p.t, p.y.data(), p.yp.data(), r.data());
    for (int i = 0; i < n; ++i) {
      EXPECT_TRUE(std::isfinite(r[i]))
          << label << ": residual " << i << " is " << r[i] << " at " << p.what;
    }
    for (double cj : kCjValues) {
      testing::JacobianCheck check = testing::checkJacobian(dae, p.t, p.y, p.yp, cj);
      summary.maxError = std::max(summary.maxError, check.maxError);
      EXPECT_LT(check.maxError, kMaxError)
          << label << ", " << p.what << ", cj = " << cj << ": d(residual " << check.row << ")/d("
          << dae.variableName(check.column) << ") is " << check.analytic << " analytically but "
          << check.finiteDifference << " by finite differences";
    }
    ++summary.points;
  }
  return summary;
}

TEST(Jacobian, EveryShippedModelMatchesFiniteDifferences) {
  std::vector<fs::path> files = modelFiles();
  int checked = 0;
  for (const fs::path& file : files) {
    const std::string name = relativeName(file);
    const std::string text = readText(file);
    if (std::string reason = invalidMarkerLine(text); !reason.empty()) {
      std::printf("[jacobian] %s: skipped, deliberately invalid: %s\n", name.c_str(),
                  reason.c_str());
      continue;
    }
    // examples/mechanics/MuscleOnMSL.mo runs only with the MSL, which is not part of the project.
    if (text.find("NEEDS THE MSL") != std::string::npos) {
      std::printf("[jacobian] %s: skipped, needs the MSL\n", name.c_str());
      continue;
    }
    std::vector<std::string> classes;
    // Outlives the try block: a parse error's location points into it.
    lang::SourceManager sources;
    try {
      classes = simulatableClasses(lang::parseFile(*sources.add(file.string(), text)));
    } catch (const lang::ModelError& e) {
      ADD_FAILURE() << name << " does not parse: " << e.format();
      continue;
    }
    if (classes.empty()) {
      std::printf("[jacobian] %s: skipped, no top-level model\n", name.c_str());
      continue;
    }
    for (const std::string& cls : classes) {
      try {
        ModelSummary s = checkModel(sources, file, cls);
        std::printf("[jacobian] %s (%s): %d unknowns, %d points x %zu cj, max error %.2e\n",
                    name.c_str(), cls.c_str(), s.size, s.points, std::size(kCjValues), s.maxError);
        if (s.size > 0) {
          EXPECT_GE(s.points, 5 + kRandomPoints) << name << " (" << cls << ")";
        }
        ++checked;
      } catch (const lang::ModelError& e) {
        ADD_FAILURE() << name << " (" << cls << ") does not compile: " << e.format();
      } catch (const sim::SolverError& e) {
        ADD_FAILURE() << name << " (" << cls << "): the simulation failed at t = " << e.time()
                      << ": " << e.what();
      }
    }
  }
  // The glob found the bundled examples.
  EXPECT_GE(checked, 4) << "expected at least the tank, mechanics and control examples";
}

// max(a, b) + min(a, b) = a + b everywhere, so the Jacobian of a residual written with both
// must not depend on which operand wins a tie. At a tie the analytic derivative has to pick
// different operands for max and min (one of the two comparisons non-strict); the orifice law
// (p_up = max, p_dn = min of the port pressures) relies on it when a tank settles exactly at
// its supply pressure, as TankCharge does.
TEST(Jacobian, MaxAndMinAtATieDifferentiateConsistently) {
  const std::string text =
      "model MaxMinTie\n"
      "  parameter Real ps = 2;\n"
      "  Real x(start = 2, fixed = true) \"starts at the tie x = ps\";\n"
      "  Real hi;\n"
      "  Real lo;\n"
      "equation\n"
      "  hi = max(x, ps);\n"
      "  lo = min(x, ps);\n"
      "  der(x) = 2*ps - hi - lo \"= ps - x, smooth through the tie\";\n"
      "end MaxMinTie;\n";
  lang::SourceManager sources;
  LoadOptions options;
  options.bundledLibrary = false;
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "MaxMinTie.mo", text, options));
  sim::DaeRun dae(model, sim::parameterValues(model, {}));
  ASSERT_EQ(dae.size(), 1);
  const std::vector<double> y = {2.0}, yp = {0.0};
  // Away from the tie both agree.
  const std::vector<double> yOff = {2.5}, ypOff = {-0.5};
  EXPECT_LT(testing::maxJacobianError(dae, 0.0, yOff, ypOff, 1.0), kMaxError);
  // At the tie: d(residual)/dx = cj + 1.
  testing::JacobianCheck check = testing::checkJacobian(dae, 0.0, y, yp, 1.0);
  EXPECT_NEAR(check.finiteDifference, 2.0, 1e-8);
  EXPECT_LT(check.maxError, kMaxError)
      << "analytic d(der(x) - 2 ps + max(x, ps) + min(x, ps))/dx "
      << "at x = ps is " << check.analytic << ", expected cj + 1 = 2";
}

}  // namespace
}  // namespace pneumo
