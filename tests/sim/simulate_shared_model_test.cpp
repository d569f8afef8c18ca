// One compiled model, several runs at once: the compiled model is read-only during a run (all
// that a run changes lives in its own sim::DaeRun and Run), so two threads simulating it with
// different parameter values must each give, bit for bit, what the same run gives alone.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

// A damped oscillator kicked by a sampled controller, with a state event (the relation
// x > xLimit) and an algebraic variable: parameters, discrete values, relations and samples
// all change during a run.
constexpr const char* kModel = R"(model SharedRun
  parameter Real k = 4;
  parameter Real d = 0.2;
  parameter Real amp = 1;
  parameter Real xLimit = 0.3;
  discrete Real u(start = 0, fixed = true);
  Real x(start = 1, fixed = true);
  Real v(start = 0, fixed = true);
  Real f;
  Real y;
equation
  when sample(0, 0.05) then
    u = if pre(u) > 0 then -amp else amp;
  end when;
  f = k*x + d*v;
  y = if x > xLimit then x - xLimit else 0;
  der(x) = v;
  der(v) = -f + u - 2*y;
end SharedRun;
)";

const std::vector<std::string> kColumns = {"x", "v", "f", "y", "u"};

structure::CompiledModel compileModel() {
  lang::SourceManager sources;
  return structure::compileStructure(flattenText(sources, "shared.mo", kModel, {}));
}

sim::SimulationOptions runOptions(double k, double amp) {
  sim::SimulationOptions options;
  options.stop = 3.0;
  options.interval = 0.01;
  options.overrides = {{"k", k}, {"amp", amp}};
  return options;
}

// Bit for bit: the same times and the same bytes in every column.
void expectIdentical(const testing::TableSink& a, const testing::TableSink& b) {
  ASSERT_EQ(a.times().size(), b.times().size());
  EXPECT_EQ(0, std::memcmp(a.times().data(), b.times().data(), a.times().size() * sizeof(double)));
  for (const std::string& name : kColumns) {
    const std::vector<double>& ca = a.column(name);
    const std::vector<double>& cb = b.column(name);
    ASSERT_EQ(ca.size(), cb.size()) << name;
    EXPECT_EQ(0, std::memcmp(ca.data(), cb.data(), ca.size() * sizeof(double))) << name;
  }
}

TEST(SimulateSharedModel, TwoThreadsWithDifferentParametersMatchTheirSerialRuns) {
  const structure::CompiledModel model = compileModel();
  ASSERT_FALSE(model.events.crossingRelations.empty());
  const std::vector<std::pair<double, double>> cases = {{4.0, 1.0}, {9.0, 0.5}};

  std::vector<testing::TableSink> serial(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    sim::simulate(model, runOptions(cases[i].first, cases[i].second), serial[i]);
  }
  // The two parameter sets give different results, so a run that read the other's values
  // could not pass as its own.
  EXPECT_NE(serial[0].last("x"), serial[1].last("x"));

  // Several rounds, so that the runs overlap in many different ways.
  for (int round = 0; round < 4; ++round) {
    std::vector<testing::TableSink> parallel(cases.size());
    std::vector<std::string> errors(cases.size());
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      threads.emplace_back([&, i] {
        try {
          sim::simulate(model, runOptions(cases[i].first, cases[i].second), parallel[i]);
        } catch (const std::exception& e) {
          errors[i] = e.what();
        }
      });
    }
    for (std::thread& t : threads) t.join();
    for (std::size_t i = 0; i < cases.size(); ++i) {
      ASSERT_EQ(errors[i], "") << "round " << round << ", case " << i;
      expectIdentical(serial[i], parallel[i]);
    }
  }
}

}  // namespace
}  // namespace pneumo
