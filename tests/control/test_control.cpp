// Controllers of Pneumo.Control on plants with known closed-loop answers, and the
// sampled blocks against hand-computed discrete sequences.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace pneumo {
namespace {

class Table : public sim::RowSink {
 public:
  void header(const std::vector<std::string>& names) override {
    names_ = names;
    cols_.assign(names.size(), {});
  }
  void row(double t, const std::vector<double>& v) override {
    times.push_back(t);
    for (std::size_t i = 0; i < v.size(); ++i) cols_[i].push_back(v[i]);
  }
  const std::vector<double>& col(const std::string& n) const {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == n) return cols_[i];
    }
    throw std::out_of_range(n);
  }
  // Value just after the event at time t (the last row stamped t).
  double after(const std::string& n, double t) const {
    const std::vector<double>& c = col(n);
    double v = NAN;
    for (std::size_t i = 0; i < times.size(); ++i) {
      if (std::abs(times[i] - t) < 1e-12) v = c[i];
    }
    return v;
  }
  std::vector<double> times;

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<double>> cols_;
};

Table run(const std::string& text, double stop, double interval, double rtol = 1e-10) {
  lang::SourceManager sources;
  structure::CompiledModel model = structure::compileStructure(flattenText(sources, "control.mo", text, {}));
  Table t;
  sim::SimulationOptions o;
  o.stop = stop;
  o.interval = interval;
  o.rtol = rtol;
  o.atol = 1e-12;
  sim::simulate(model, o, t);
  return t;
}

// A double integrator J der(w) = u under the controller `ctrl` (declared with modifiers).
std::string doubleIntegrator(const std::string& ctrl, const std::string& reference, double theta0, double omega0,
                             const std::string& extra = "") {
  return "model Loop\n"
         "  parameter Real J = 0.1;\n"
         "  Real theta(start = " + std::to_string(theta0) + ", fixed = true);\n"
         "  Real omega(start = " + std::to_string(omega0) + ", fixed = true);\n"
         "  " + ctrl + ";\n" + extra +
         "equation\n"
         "  der(theta) = omega;\n"
         "  J*der(omega) = c.u;\n"
         "  c.r = " + reference + ";\n"
         "  c.dr = 0;\n"
         "  c.ddr = 0;\n"
         "  c.y = theta;\n"
         "  c.dy = omega;\n"
         "end Loop;\n";
}

TEST(Control, PSMCWithoutSlidingTermEqualsDiscretePID) {
  // H = 0 and no torque limit: Kikuuwe's PSMC is the backward-Euler PID.
  const std::string pid = doubleIntegrator("Pneumo.Control.SampledPID c(kp = 4, ki = 2, kd = 0.5, Tf = 0, Ts = 0.01)", "1", 0, 0);
  const std::string psmc = doubleIntegrator("Pneumo.Control.SampledPSMC c(K = 4, L = 2, B = 0.5, H = 0, u_max = 1e9, Ts = 0.01)", "1", 0, 0);
  Table a = run(pid, 1.0, 0.01), b = run(psmc, 1.0, 0.01);
  ASSERT_EQ(a.times.size(), b.times.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.times.size(); ++i) worst = std::max(worst, std::abs(a.col("c.u")[i] - b.col("c.u")[i]));
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(std::abs(a.col("c.u").back()), 0.0);
}

TEST(Control, SampledPIDMatchesAHandComputedSequence) {
  // Open loop: y = 0 and a ramp reference r = 10 t, kp = 2, ki = 3, kd = 0.5, Tf = 0.02, Ts = 0.1.
  const std::string text =
      "model Open\n"
      "  Pneumo.Control.SampledPID c(kp = 2, ki = 3, kd = 0.5, Tf = 0.02, Ts = 0.1);\n"
      "equation\n"
      "  c.r = 10*time;\n  c.dr = 10;\n  c.ddr = 0;\n  c.y = 0;\n  c.dy = 0;\n"
      "end Open;\n";
  Table t = run(text, 0.5, 0.1);
  double e1 = 0, I = 0, D = 0;
  for (int k = 0; k <= 5; ++k) {
    double tk = 0.1 * k, e = 10 * tk;
    D = (0.02 * D + e - e1) / (0.02 + 0.1);
    I += 0.1 * e;
    double u = 2 * e + 3 * I + 0.5 * D;
    EXPECT_NEAR(t.after("c.u", tk), u, 1e-9) << "sample " << k;
    e1 = e;
  }
}

TEST(Control, SlidingModeReachesTheBoundaryLayerInThePredictedTime) {
  // lambda = 0: s = -omega, and |s| falls at k/J until the layer |s| = phi.
  const double J = 0.1, k = 2, phi = 0.05, v0 = 1.0;
  const std::string text = doubleIntegrator("Pneumo.Control.SlidingMode c(lambda = 0, k = 2, phi = 0.05)", "0", 0, v0);
  Table t = run(text, 0.2, 1e-4);
  double tReach = (v0 - phi) * J / k;
  const std::vector<double>& s = t.col("c.s");
  double crossing = NAN;
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (std::abs(s[i - 1]) > phi && std::abs(s[i]) <= phi) {
      // Linear interpolation between the two rows.
      double f = (std::abs(s[i - 1]) - phi) / (std::abs(s[i - 1]) - std::abs(s[i]));
      crossing = t.times[i - 1] + f * (t.times[i] - t.times[i - 1]);
      break;
    }
  }
  EXPECT_NEAR(crossing, tReach, 1e-6);
}

TEST(Control, EPSMCWithoutSwitchingMatchesTheLinearClosedLoop) {
  // Gamma = 0 makes eqs. 26-28 linear; integrate them independently (RK4) and compare.
  const double J = 0.1, Kp = 400, H = 20, I = 50, mp = 1;
  const std::string text = doubleIntegrator(
      "Pneumo.Control.EPSMC c(J = 0.1, Kp = 400, H = 20, I = 50, Gamma = 0, m_p = 1, p_start = 0.2)", "0", 0.2, 0,
      "");
  std::string model = text;
  model.replace(model.find("  c.y = theta;"), 0, "  c.tau_model = 0;\n");
  Table t = run(model, 0.5, 0.01);
  // State: theta, omega, p, w_p, Ip with r = dr = ddr = 0.
  auto f = [&](const std::vector<double>& x) {
    double th = x[0], w = x[1], p = x[2], w_p = x[3];
    double u = J * (Kp * (p - th) + H * (0 - w) + I * (0 - th));
    return std::vector<double>{
        w, u / J, w_p, (-Kp * (p - th) + mp * H * (0 - w_p) + mp * I * (0 - p)) / mp, 0 - p};
  };
  std::vector<double> x = {0.2, 0, 0.2, 0, 0};
  double h = 1e-5;
  for (int step = 0; step < 50000; ++step) {
    auto k1 = f(x);
    std::vector<double> x2(5), x3(5), x4(5);
    for (int i = 0; i < 5; ++i) x2[i] = x[i] + h / 2 * k1[i];
    auto k2 = f(x2);
    for (int i = 0; i < 5; ++i) x3[i] = x[i] + h / 2 * k2[i];
    auto k3 = f(x3);
    for (int i = 0; i < 5; ++i) x4[i] = x[i] + h * k3[i];
    auto k4 = f(x4);
    for (int i = 0; i < 5; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  EXPECT_NEAR(t.col("theta").back(), x[0], 1e-6);
  EXPECT_NEAR(t.col("c.p").back(), x[2], 1e-6);
}

TEST(Control, FuzzyInferenceFollowsItsRuleTable) {
  const std::string text =
      "model Fz\n"
      "  Pneumo.Control.FuzzyInference f;\n"
      "equation\n"
      "  f.en = -1 + 2*time;\n"
      "  f.den = 0.25;\n"
      "end Fz;\n";
  Table t = run(text, 1.0, 0.25);
  // At a centre c_i of the error sets, with de half ZE and half PS, the rules (i, ZE) -> C_i and
  // (i, PS) -> C_i+1 fire at 0.5 each: v = c_i + 0.25 (and 1 at the top, where both give PB).
  const double expected[] = {-0.75, -0.25, 0.25, 0.75, 1.0};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(t.col("f.v")[i], expected[i], 1e-12) << "row " << i;
}

TEST(Control, AllocationSplitsTheTorqueAroundTheMeanPressure) {
  const std::string text =
      "model A\n"
      "  Pneumo.Control.AntagonisticAllocation a(r = 0.03, kF = 2.5e-3, p_mean = 4e5, kv = 5e-5);\n"
      "equation\n"
      "  a.tau = 3;\n  a.p_flexor = 4e5;\n  a.p_extensor = 4e5;\n"
      "end A;\n";
  Table t = run(text, 0.01, 0.01);
  double dp = 3 / (0.03 * 2.5e-3);  // 40 kPa
  EXPECT_NEAR(t.col("a.p_set_flexor").back(), 4e5 + dp / 2, 1e-6);
  EXPECT_NEAR(t.col("a.p_set_extensor").back(), 4e5 - dp / 2, 1e-6);
  EXPECT_NEAR(t.col("a.u_flexor").back(), 5 + 5e-5 * dp / 2, 1e-9);
  EXPECT_NEAR(t.col("a.u_extensor").back(), 5 - 5e-5 * dp / 2, 1e-9);
}

}  // namespace
}  // namespace pneumo
