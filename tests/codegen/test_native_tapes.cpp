// simulate --compile: the residual, Jacobian and root-function tapes compiled to native code
// (codegen/native_tapes.h) compute the tape interpreter's values bit for bit, simulate to the
// same rows, are found in the cache the second time, and report a missing or failing compiler.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "codegen/native_tapes.h"
#include "tests/codegen/harness.h"

namespace pneumo {
namespace {

using namespace cgtest;

codegen::NativeOptions cacheIn(const std::string& name) {
  codegen::NativeOptions options;
  options.compiler = PNEUMO_CXX;
  options.cacheDir = (kWork / ("native-" + name)).string();
  std::filesystem::remove_all(options.cacheDir);
  return options;
}

// Tape and native function at the same banks. cache carries the native function's
// parameter-only values from call to call; they are computed again when refreshInvariants
// says an input of theirs changed.
void expectSameValues(const sym::Tape& tape, sim::NativeFn native, const double* const* banks,
                      sym::TapeCache& cache) {
  std::vector<double> interpreted(tape.numOutputs()), compiled(tape.numOutputs(), -1.0);
  std::vector<double> work(std::max<std::size_t>(tape.workSize(), 1));
  tape.eval(banks, interpreted.data(), work.data());
  const bool recompute = tape.refreshInvariants(banks, cache);
  native(banks, compiled.data(), cache.work.data(), recompute ? 1 : 0);
  for (std::size_t i = 0; i < interpreted.size(); ++i) {
    // Bit for bit (NaN compares by being NaN on both sides).
    if (std::isnan(interpreted[i])) {
      EXPECT_TRUE(std::isnan(compiled[i])) << "output " << i;
    } else {
      EXPECT_EQ(interpreted[i], compiled[i]) << "output " << i;
    }
  }
}

// The open-loop knee rig: stream mixing, ISO 6358 orifices, the muscle's force table, the
// cable and end-stop relations.
TEST(NativeTapes, KneeRigTapesMatchTheInterpreterBitForBit) {
  structure::CompiledModel model = compileExample("models/KneeRig/KneeRigOpenLoop.mo");
  std::unique_ptr<codegen::NativeTapes> native =
      codegen::NativeTapes::build(model, cacheIn("knee"));
  ASSERT_FALSE(native->fromCache());
  sim::DaeRun dae(model, sim::parameterValues(model, {}));
  std::vector<double> y = dae.initialY(), yp(y.size(), 0.0);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> spread(0.5, 1.5);
  // The parameter-only values are kept from one trial to the next, until trial 10 changes the
  // parameters.
  sym::TapeCache residualKept, jacobianKept, rootsKept;
  int recomputed = 0;
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    if (trial == 10) {
      std::vector<double> scaled = dae.discreteState();
      for (double& p : scaled) p *= 1.001;
      dae.setDiscreteState(scaled);
    }
    // Start values, then random points around them (and y' of either sign).
    if (trial > 0) {
      for (std::size_t i = 0; i < y.size(); ++i) {
        y[i] = (y[i] == 0.0 ? 1e-3 : y[i]) * spread(random);
        yp[i] = spread(random) - 1.0;
      }
    }
    double scalars[3] = {0.1 * trial, spread(random), 0.0};
    const double* banks[structure::kNumBanks] = {scalars,
                                                 y.data(),
                                                 yp.data(),
                                                 dae.discreteState().data(),
                                                 dae.preBank().data(),
                                                 dae.relationBank().data(),
                                                 dae.sampleBank().data()};
    sym::TapeCache probe = residualKept;
    recomputed += model.residualTape.refreshInvariants(banks, probe) ? 1 : 0;
    expectSameValues(model.residualTape, native->functions().residual, banks, residualKept);
    expectSameValues(model.jacobianTape, native->functions().jacobian, banks, jacobianKept);
    expectSameValues(model.events.crossingTape, native->functions().roots, banks, rootsKept);
  }
  // Computed at the first trial and when the parameters changed, reused at the others.
  EXPECT_EQ(recomputed, 2);
}

// Simulates file to stop interpreted and natively: the same IDA statistics and rows.
void expectSameRows(const std::string& file, const std::string& cacheName, double stop,
                    std::vector<std::string> vars) {
  structure::CompiledModel model = compileExample(file);
  std::unique_ptr<codegen::NativeTapes> native =
      codegen::NativeTapes::build(model, cacheIn(cacheName));
  sim::SimulationOptions options;
  options.stop = stop;
  options.vars = std::move(vars);
  TableSink interpreted, compiled;
  const sim::SimulationResult a = sim::simulate(model, options, interpreted);
  options.native = native->functions();
  const sim::SimulationResult b = sim::simulate(model, options, compiled);
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  EXPECT_EQ(a.stats.residualEvals, b.stats.residualEvals);
  ASSERT_EQ(interpreted.table.rows.size(), compiled.table.rows.size());
  for (std::size_t r = 0; r < interpreted.table.rows.size(); ++r) {
    ASSERT_EQ(interpreted.table.rows[r], compiled.table.rows[r]) << "row " << r;
  }
}

TEST(NativeTapes, SimulationWritesTheSameRows) {
  expectSameRows("models/KneeRig/KneeRigOpenLoop.mo", "knee-sim", 2.0,
                 {"rig.shank.phi", "rig.flexor.p", "rig.extensor.p", "rig.valveF.pathPA.m_flow"});
}

// The sampled EPSMC controller changes its discrete variables, which the native functions'
// kept parameter-only values read, at every sample (1 kHz): they must be recomputed each time.
TEST(NativeTapes, SampledControllerWritesTheSameRows) {
  expectSameRows("models/KneeRig/KneeRigEPSMC.mo", "epsmc-sim", 0.2,
                 {"theta_deg", "rig.u_flexor", "rig.u_extensor", "rig.flexor.p"});
}

TEST(NativeTapes, SecondBuildComesFromTheCache) {
  structure::CompiledModel model = compileExample("examples/tank/TankCharge.mo");
  codegen::NativeOptions options = cacheIn("tank");
  std::unique_ptr<codegen::NativeTapes> first = codegen::NativeTapes::build(model, options);
  std::unique_ptr<codegen::NativeTapes> second = codegen::NativeTapes::build(model, options);
  EXPECT_FALSE(first->fromCache());
  EXPECT_TRUE(second->fromCache());
  EXPECT_EQ(first->path(), second->path());
  // Only the finished shared object and its check file (size and hash) are left in the cache.
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(options.cacheDir)) {
    EXPECT_TRUE(entry.path().extension() == ".so" || entry.path().string() == first->path() + ".check")
        << entry.path();
    ++files;
  }
  EXPECT_EQ(files, 2);
}

// The message NativeTapes::build throws with this compiler ("" when it does not throw).
std::string buildError(const structure::CompiledModel& model,
                       const codegen::NativeOptions& options) {
  try {
    codegen::NativeTapes::build(model, options);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(NativeTapes, MissingOrFailingCompilerIsReported) {
  structure::CompiledModel model = compileExample("examples/tank/TankCharge.mo");
  codegen::NativeOptions missing = cacheIn("missing");
  missing.compiler = "/nonexistent/c++";
  const std::string notStarted = buildError(model, missing);
  EXPECT_NE(notStarted.find("could not be started (is a C++ compiler installed? set CXX)"),
            std::string::npos)
      << notStarted;
  codegen::NativeOptions failing = cacheIn("failing");
  failing.compiler = "false";
  const std::string failed = buildError(model, failing);
  EXPECT_NE(failed.find("failed with status 1"), std::string::npos) << failed;
  // Nothing half-made is left to be loaded later.
  for (const auto& entry : std::filesystem::directory_iterator(failing.cacheDir)) {
    EXPECT_NE(entry.path().extension(), ".so") << entry.path();
  }
}

}  // namespace
}  // namespace pneumo
