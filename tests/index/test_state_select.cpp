// StateSelect in the dummy-derivative choice (Modelica 3.6, 4.9.8): a relative coordinate
// declared stateSelect = prefer is kept as the state where the matching alone would demote
// it, both when the other candidate is solved by an undifferentiated equation (w = der(phi))
// and along a chain of differentiated equations (a spring-damper to the ground through
// aliases, as in the MSL's mechanics). Checked against the closed-form oscillator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/lang/diagnostics.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

struct Loaded {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  structure::CompiledModel model;
};

Loaded loadText(const std::string& text) {
  Loaded l;
  LoadOptions options;
  options.bundledLibrary = false;
  l.model = structure::compileStructure(flattenText(*l.sources, "select.mo", text, options));
  return l;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : " ") + s;
  return out;
}

// An inertia J on a spring-damper to a fixed point phi0 = 0:
// J der(w) = -c phi_rel - d w_rel, phi_rel = phi - phi0, w_rel = der(phi_rel); with J = 1,
// c = 100, d = 0 and phi_rel(0) = 1e-4: phi_rel = 1e-4 cos(10 t).
std::string oscillator(const std::string& relativeSelect, const std::string& chain) {
  return "model Oscillator\n"
         "  parameter Real c = 100;\n"
         "  parameter Real phi0 = 0;\n"
         "  Real phi(start = 0);\n"
         "  Real w(start = 0, fixed = true);\n"
         "  Real phiFixed;\n"
         "  Real phiA;\n"
         "  Real phiB;\n"
         "  Real phi_rel(stateSelect = " +
         relativeSelect +
         ", nominal = 1e-4, start = 1e-4, fixed = true);\n"
         "  Real w_rel(stateSelect = " +
         relativeSelect +
         ");\n"
         "equation\n"
         "  w = der(phi);\n"
         "  der(w) = -c * phi_rel;\n"
         "  phiFixed = phi0;\n"
         "  phiA = phiFixed;\n" +
         chain +
         "  phi_rel = phiB - phiA;\n"
         "  w_rel = der(phi_rel);\n"
         "end Oscillator;\n";
}

// The flange of the inertia as the spring's flange b directly, and through a second
// differentiated equation (a connection to a flange variable that is itself a coordinate).
const std::string kDirect = "  phiB = phi;\n";

TEST(StateSelect, PreferKeepsTheRelativeAngleWhereTheMatchingWouldDemoteIt) {
  Loaded l = loadText(oscillator("StateSelect.prefer", kDirect));
  const structure::StructureReport& r = l.model.report;
  EXPECT_EQ(joined(r.stateNames), "w phi_rel");
  ASSERT_EQ(r.stateSelection.size(), 1u);
  EXPECT_NE(r.stateSelection[0].find("static: phi_rel of "), std::string::npos)
      << r.stateSelection[0];
  sim::SimulationOptions options;
  options.stop = 1.0;
  options.interval = 0.01;
  options.rtol = 1e-6;
  testing::TableSink sink;
  sim::simulate(l.model, options, sink);
  const std::vector<double>& t = sink.times();
  const std::vector<double>& x = sink.column("phi_rel");
  double worst = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i)
    worst = std::max(worst, std::abs(x[i] - 1e-4 * std::cos(10.0 * t[i])));
  // The nominal 1e-4 scales atol of the state phi_rel: the error is relative to 1e-4.
  EXPECT_LT(worst, 1e-4 * 1e-4) << worst;
}

TEST(StateSelect, DefaultKeepsTheMatchingsChoice) {
  // Without stateSelect the matching's choice stays: phi is the state, phi_rel follows.
  Loaded l = loadText(oscillator("StateSelect.default", kDirect));
  EXPECT_EQ(joined(l.model.report.stateNames), "phi w");
}

TEST(StateSelect, AvoidOnTheOtherCandidateHandsTheStateToTheDefaultOne) {
  // phi avoided and phi_rel default: phi_rel (the higher priority) is kept.
  std::string text = oscillator("StateSelect.default", kDirect);
  text.replace(text.find("Real phi(start = 0)"), 19,
               "Real phi(start = 0, stateSelect = StateSelect.avoid)");
  Loaded l = loadText(text);
  EXPECT_EQ(joined(l.model.report.stateNames), "w phi_rel");
}

TEST(StateSelect, PreferAlongAChainOfDifferentiatedConstraints) {
  // phi_rel and w_rel both: the chain links the spring's flange to the inertia through a
  // flange coordinate differentiated twice (index 3), as a connection to a sensor does.
  const std::string text =
      "model Chain\n"
      "  parameter Real c = 100;\n"
      "  parameter Real phi0 = 0;\n"
      "  Real phi(start = 0);\n"
      "  Real w(start = 0);\n"
      "  Real flange;\n"
      "  Real ground;\n"
      "  Real phi_rel(stateSelect = StateSelect.prefer, nominal = 1e-4, "
      "start = 1e-4, fixed = true);\n"
      "  Real w_rel(stateSelect = StateSelect.prefer, start = 0, "
      "fixed = true);\n"
      "  Real a_rel;\n"
      "equation\n"
      "  w = der(phi);\n"
      "  der(w) = -c * phi_rel;\n"
      "  flange = phi;\n"
      "  ground = phi0;\n"
      "  phi_rel = flange - ground;\n"
      "  w_rel = der(phi_rel);\n"
      "  a_rel = der(w_rel);\n"
      "end Chain;\n";
  Loaded l = loadText(text);
  // The relative angle and its derivative (w_rel is its alias) instead of phi and w.
  EXPECT_EQ(joined(l.model.report.stateNames), "phi_rel der(phi_rel)");
  sim::SimulationOptions options;
  options.stop = 1.0;
  options.interval = 0.01;
  options.rtol = 1e-6;
  testing::TableSink sink;
  sim::simulate(l.model, options, sink);
  const std::vector<double>& t = sink.times();
  const std::vector<double>& x = sink.column("phi_rel");
  const std::vector<double>& v = sink.column("w");
  double worst = 0.0, worstW = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    worst = std::max(worst, std::abs(x[i] - 1e-4 * std::cos(10.0 * t[i])));
    worstW = std::max(worstW, std::abs(v[i] + 1e-3 * std::sin(10.0 * t[i])));
  }
  EXPECT_LT(worst, 1e-4 * 1e-4) << worst;
  EXPECT_LT(worstW, 1e-3 * 1e-4) << worstW;
}

}  // namespace
}  // namespace pneumo
