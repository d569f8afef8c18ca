// The first-order lag the fit tests estimate (T der(y) + y = k u, u replayed from the data),
// the truth that generates their data (k = 2, T = 0.5, u a ramp to 1 at t = 1 with its
// breakpoint on a sample, so the replayed input is exactly this one), and a row collector.
#pragma once

#include <string>
#include <vector>

#include "engine/sim/simulate.h"

namespace pneumo::testing {

inline const char* kLag = R"(
model Lag
  parameter Real k(min = 0) = 1;
  parameter Real T(min = 0.01, max = 10) = 1;
  input Real u(start = 0);
  Real y(start = 0, fixed = true);
equation
  T*der(y) + y = k*u;
end Lag;
)";

inline const char* kLagTruth = R"(
model LagTruth
  parameter Real k = 2;
  parameter Real T = 0.5;
  Real u;
  Real y(start = 0, fixed = true);
equation
  u = noEvent(min(time, 1));
  T*der(y) + y = k*u;
end LagTruth;
)";

// The rows of a run, a repeated time (an event's second row) kept once.
class Rows : public sim::RowSink {
 public:
  void header(const std::vector<std::string>&) override {}
  void row(double t, const std::vector<double>& v) override {
    if (!time.empty() && time.back() == t) return;
    time.push_back(t);
    values.push_back(v);
  }
  std::vector<double> time;
  std::vector<std::vector<double>> values;
};

}  // namespace pneumo::testing
