// The sampled input/output blocks of the component library (Pneumo.SampledIO) and the knee's
// Coulomb friction (Pneumo.Mechanics.Shank), simulated through the whole pipeline and compared
// with closed forms: the floor of each sample, the Park-Miller sequence through Box-Muller, the
// play operator and dead band on a triangle, the input one sample late, the filtered
// difference of a ramp, and the friction-braked shank's exponential decay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

using testing::TableSink;

struct Loaded {
  std::unique_ptr<lang::SourceManager> sources = std::make_unique<lang::SourceManager>();
  structure::CompiledModel model;
};

std::unique_ptr<Loaded> loadText(const std::string& name, const std::string& text) {
  auto loaded = std::make_unique<Loaded>();
  loaded->model =
      structure::compileStructure(flattenText(*loaded->sources, name, text, LoadOptions{}));
  return loaded;
}

TableSink run(const Loaded& loaded, double stop, double interval, std::vector<std::string> vars,
              std::vector<std::pair<std::string, double>> overrides = {}) {
  sim::SimulationOptions options;
  options.start = 0.0;
  options.stop = stop;
  options.interval = interval;
  options.rtol = 1e-9;
  options.overrides = std::move(overrides);
  options.vars = std::move(vars);
  TableSink sink;
  sim::simulate(loaded.model, options, sink);
  return sink;
}

// The rows strictly between two samples (a sample instant has a left and a right row), with
// the index k of the last sample before them: what a held output must show.
template <class Check>
void betweenSamples(const TableSink& t, double Ts, Check check) {
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double s = t.times()[i];
    const double k = std::floor(s / Ts + 1e-9);
    if (std::abs(s - k * Ts) < 1e-9) continue;
    check(i, static_cast<int>(k), s);
  }
}

// A ramp u = 0.2 + t held through each block (a state, so that the solver steps).
const char* kRampModel =
    "model Ramped\n"
    "  Real x(start = 0.2, fixed = true);\n"
    "  Pneumo.SampledIO.Quantizer q(resolution = 0.27, Ts = 0.1);\n"
    "  Pneumo.SampledIO.Quantizer exact(Ts = 0.1);\n"
    "  Pneumo.SampledIO.UnitDelay late(Ts = 0.1, y_start = -1);\n"
    "  Pneumo.SampledIO.UnitDelay through(Ts = 0.1, on = 0);\n"
    "  Pneumo.SampledIO.Difference rate(Ts = 0.1, Tf = 0.05, u_start = 0.6);\n"
    "equation\n"
    "  der(x) = 1;\n"
    "  q.u = x;\n"
    "  exact.u = x;\n"
    "  late.u = x;\n"
    "  through.u = x;\n"
    "  rate.u = 3*x;\n"
    "end Ramped;\n";

TEST(SampledIO, QuantizerHoldsTheFloorOfEachSampleInQuanta) {
  std::unique_ptr<Loaded> loaded = loadText("Ramped.mo", kRampModel);
  TableSink t = run(*loaded, 2, 0.01, {"x", "q.y", "exact.y"});
  int rows = 0;
  betweenSamples(t, 0.1, [&](std::size_t i, int k, double s) {
    // No sample 0.2 + 0.1 k falls within 1e-9 of a multiple of 0.27 (the ramp's integration
    // error), so the floor is that of the exact sample.
    const double sampled = 0.2 + 0.1 * k;
    EXPECT_NEAR(t.column("q.y")[i], 0.27 * std::floor(sampled / 0.27), 1e-12) << "t = " << s;
    // resolution = 0: the sample itself, held.
    EXPECT_NEAR(t.column("exact.y")[i], sampled, 1e-12) << "t = " << s;
    ++rows;
  });
  EXPECT_GT(rows, 150);
  // The last sample (t = 1.9, u = 2.1) is 7 whole quanta, 1.89.
  EXPECT_NEAR(t.column("q.y")[t.times().size() - 2], 1.89, 1e-12);
}

TEST(SampledIO, UnitDelayGivesThePreviousSample) {
  std::unique_ptr<Loaded> loaded = loadText("Ramped.mo", kRampModel);
  TableSink t = run(*loaded, 1, 0.01, {"late.y", "through.y"});
  betweenSamples(t, 0.1, [&](std::size_t i, int k, double s) {
    // Sample k shows the input of sample k - 1; before the first there is y_start.
    const double expected = k == 0 ? -1.0 : 0.2 + 0.1 * (k - 1);
    EXPECT_NEAR(t.column("late.y")[i], expected, 1e-12) << "t = " << s;
    EXPECT_NEAR(t.column("through.y")[i], 0.2 + 0.1 * k, 1e-12) << "t = " << s;
  });
}

TEST(SampledIO, FilteredDifferenceOfARampApproachesItsSlope) {
  std::unique_ptr<Loaded> loaded = loadText("Ramped.mo", kRampModel);
  TableSink t = run(*loaded, 2, 0.01, {"rate.y"});
  // y_k = a y_k-1 + 3 Ts / (Tf + Ts), a = Tf / (Tf + Ts), y_0 = 0: y_k = 3 (1 - a^k).
  const double a = 0.05 / 0.15;
  betweenSamples(t, 0.1, [&](std::size_t i, int k, double s) {
    // The ramp is integrated by IDA (rtol 1e-9): its error, divided by Ts, bounds the tolerance.
    EXPECT_NEAR(t.column("rate.y")[i], 3 * (1 - std::pow(a, k)), 1e-7) << "t = " << s;
  });
}

// The minimal standard generator of Park and Miller, and Box-Muller, as the block's comment
// states them: x_k = 16807 x_k-1 mod (2^31 - 1), two draws per standard normal number.
std::vector<double> parkMillerNormals(std::int64_t seed, int count) {
  const std::int64_t m = 2147483647;
  std::vector<double> out;
  std::int64_t x = seed;
  for (int k = 0; k < count; ++k) {
    const std::int64_t x1 = (16807 * x) % m;
    x = (16807 * x1) % m;
    out.push_back(std::sqrt(-2 * std::log(static_cast<double>(x1) / m)) *
                  std::cos(2 * std::numbers::pi * static_cast<double>(x) / m));
  }
  return out;
}

TEST(SampledIO, GaussianNoiseIsSeededParkMillerThroughBoxMuller) {
  const std::string text =
      "model Noisy\n"
      "  Real x(start = 0, fixed = true);\n"
      "  Pneumo.SampledIO.GaussianNoise noise(sigma = 2, seed = 12345, Ts = 1e-3);\n"
      "equation\n"
      "  der(x) = 1;\n"
      "  noise.u = 1;\n"
      "end Noisy;\n";
  std::unique_ptr<Loaded> loaded = loadText("Noisy.mo", text);
  TableSink t = run(*loaded, 20, 1e-3, {"noise.y"});
  // One value per sample: the right limit at each sample instant (the row after the left one).
  std::vector<double> samples;
  for (std::size_t i = 0; i + 1 < t.times().size(); ++i) {
    if (t.times()[i + 1] == t.times()[i]) samples.push_back(t.column("noise.y")[i + 1]);
  }
  samples.insert(samples.begin(), t.column("noise.y")[0]);  // the sample at t = 0
  ASSERT_GE(samples.size(), 19999u);
  const std::vector<double> n = parkMillerNormals(12345, static_cast<int>(samples.size()));
  for (std::size_t k = 0; k < 50; ++k) EXPECT_NEAR(samples[k], 1 + 2 * n[k], 1e-12) << k;
  // Mean 1 and standard deviation 2 over 20000 draws: within 4 standard errors.
  double mean = 0, var = 0;
  for (double v : samples) mean += v;
  mean /= static_cast<double>(samples.size());
  for (double v : samples) var += (v - mean) * (v - mean);
  const double sd = std::sqrt(var / static_cast<double>(samples.size() - 1));
  const double N = static_cast<double>(samples.size());
  EXPECT_NEAR(mean, 1.0, 4 * 2 / std::sqrt(N));
  EXPECT_NEAR(sd, 2.0, 4 * 2 / std::sqrt(2 * N));
  // The same seed again gives the same values, another seed other values.
  TableSink again = run(*loaded, 1, 1e-3, {"noise.y"});
  for (std::size_t i = 0; i < again.times().size(); ++i)
    EXPECT_EQ(again.column("noise.y")[i], t.column("noise.y")[i]);
  TableSink other = run(*loaded, 1, 1e-3, {"noise.y"}, {{"noise.seed", 54321}});
  EXPECT_NE(other.column("noise.y")[5], t.column("noise.y")[5]);
}

TEST(SampledIO, DeadBandAndHysteresisOnATriangle) {
  // u rises from 5 V to 7 V over 2 s, then falls to 3 V by t = 6 s, sampled every 10 ms; dead
  // band half width b = 0.5 V, hysteresis h = 0.4 V.
  const std::string text =
      "model Triangle\n"
      "  Real x(start = 0, fixed = true);\n"
      "  Pneumo.SampledIO.DeadBandHysteresis valve(b = 0.5, h = 0.4, Ts = 0.01);\n"
      "  Pneumo.SampledIO.DeadBandHysteresis ideal(Ts = 0.01);\n"
      "equation\n"
      "  der(x) = 1;\n"
      "  valve.u = if time < 2 then 5 + time else 9 - time;\n"
      "  ideal.u = valve.u;\n"
      "end Triangle;\n";
  std::unique_ptr<Loaded> loaded = loadText("Triangle.mo", text);
  TableSink t = run(*loaded, 6, 0.005, {"valve.y", "ideal.y", "valve.z"});
  const double b = 0.5, h = 0.4;
  // The play: on the rise z = v - h/2 once v > h/2 (0 before); at the top z = 2 - h/2; on the
  // fall z stays until v + h/2 drops below it, then z = v + h/2.
  auto z = [&](double s) {
    if (s < 2) return std::max(0.0, s - h / 2);
    const double v = 4 - s;
    return std::min(2 - h / 2, v + h / 2);
  };
  auto band = [&](double zz) { return zz > b ? zz - b : zz < -b ? zz + b : 0.0; };
  int held = 0;
  betweenSamples(t, 0.01, [&](std::size_t i, int k, double s) {
    const double sampled = 0.01 * k;
    EXPECT_NEAR(t.column("valve.z")[i], z(sampled), 1e-9) << "t = " << s;
    EXPECT_NEAR(t.column("valve.y")[i], 5 + band(z(sampled)), 1e-9) << "t = " << s;
    const double u = sampled < 2 ? 5 + sampled : 9 - sampled;
    EXPECT_NEAR(t.column("ideal.y")[i], u, 1e-9) << "t = " << s;
    if (sampled > 2.0 && sampled < 2.0 + h - 1e-9) {
      // Just after the reversal the spool does not move: the output holds its top value.
      EXPECT_NEAR(t.column("valve.y")[i], 5 + 2 - h / 2 - b, 1e-9);
      ++held;
    }
  });
  EXPECT_GT(held, 30);  // 0.4 s of holding: 39 rows between samples
}

TEST(Shank, CoulombAndViscousFrictionBrakeAFreeShankAsTheClosedFormSays) {
  // No gravity: J w' = -d w - tc tanh(w / wc). With w >> wc, tanh = 1 and
  // w(t) = (w0 + tc/d) exp(-d t / J) - tc/d, which reaches 0 at t* = J/d ln(1 + w0 d / tc).
  const std::string text =
      "model Braked\n"
      "  Pneumo.Mechanics.Shank shank(g = 0, d = 0.1, tau_coulomb = 0.2, w_coulomb = 1e-4, "
      "w_start = 2);\n"
      "end Braked;\n";
  std::unique_ptr<Loaded> loaded = loadText("Braked.mo", text);
  TableSink t = run(*loaded, 5, 1e-3, {"shank.phi", "shank.w", "shank.tau_friction"});
  const double J = 0.061 * 75 * std::pow(0.735 * 0.246 * 1.8, 2), d = 0.1, tc = 0.2, w0 = 2;
  const double tStop = J / d * std::log(1 + w0 * d / tc);
  auto w = [&](double s) { return (w0 + tc / d) * std::exp(-d * s / J) - tc / d; };
  auto phi = [&](double s) {
    return J / d * (w0 + tc / d) * (1 - std::exp(-d * s / J)) - tc / d * s;
  };
  ASSERT_LT(tStop, 4.5);
  for (std::size_t i = 0; i < t.times().size(); ++i) {
    const double s = t.times()[i];
    if (s < 0.95 * tStop) {
      // tanh(w / wc) = 1 to 1e-15 while w > 40 wc; the solver's tolerance is 1e-9.
      EXPECT_NEAR(t.column("shank.w")[i], w(s), 1e-6) << "t = " << s;
      EXPECT_NEAR(t.column("shank.tau_friction")[i], d * w(s) + tc, 1e-6) << "t = " << s;
    } else if (s > tStop + 0.1) {
      // Stopped: the smoothed friction holds it within a small creep (the tanh's width).
      EXPECT_LT(std::abs(t.column("shank.w")[i]), 1e-3) << "t = " << s;
      EXPECT_NEAR(t.column("shank.phi")[i], phi(tStop), 1e-3) << "t = " << s;
    }
  }
}

}  // namespace
}  // namespace pneumo
