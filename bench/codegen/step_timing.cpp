// Times step() of a generated model (bench/cases/codegen-step): one period = set the device inputs,
// step(), read the outputs (the work of the hand-written steps), timed as step_clock.h says.
// usage: timing [STEPS] [SUBSTEPS] [--variables] [--record NAME FILE]
//   --variables     also read every variable in each period (variables(), as the rig's loop does
//                   for its log and its limit checks)
//   --record N F    no timing: run STEPS periods and write variable N after each to file F
//                   (and check that output(k) is the output's value in variables())
// Prints "median_ns=... max_ns=... block_ns=... steps=... checksum=..." (checksum: the sum over
// the individually timed periods of (k + 1) times output k, to compare with the hand-written
// step). MODEL_NS and MODEL_HEADER name the model. A model with 4 inputs is the knee controller
// (angle, velocity, two pressures): it gets a synthetic measurement near its reference; a model
// without inputs runs on its own.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "step_clock.h"
#include MODEL_HEADER

namespace {
using M = MODEL_NS::Model;
M model;
double values[M::kNumVariables > 0 ? M::kNumVariables : 1];

// Writes variable `name` after each of `steps` periods to `path`, and checks that output(k) is
// the output's value in variables(); false when the variable does not exist or an output differs.
template <class Period>
bool record(long steps, const std::string& name, const std::string& path, Period&& period) {
  int index = -1;
  for (int k = 0; k < M::kNumVariables; ++k) {
    if (name == M::kVariableNames[k]) index = k;
  }
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (index < 0 || !out) {
    std::printf("cannot record '%s' to '%s'\n", name.c_str(), path.c_str());
    if (out) std::fclose(out);
    return false;
  }
  for (long n = 1; n <= steps; ++n) {
    period(n);
    model.variables(values);
    std::fprintf(out, "%.17g\n", values[index]);
    for (int k = 0; k < M::kNumOutputs; ++k) {
      if (model.output(k) != values[M::kOutputVariables[k]]) {
        std::printf("output %d is %.17g after step %ld, variables() says %.17g\n", k,
                    model.output(k), n, values[M::kOutputVariables[k]]);
        std::fclose(out);
        return false;
      }
    }
  }
  return std::fclose(out) == 0;
}
}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 1000000;
  const int substeps = argc > 2 ? std::atoi(argv[2]) : 1;
  bool readVariables = false;
  std::string recordName, recordPath;
  for (int a = 3; a < argc; ++a) {
    if (std::strcmp(argv[a], "--variables") == 0) {
      readVariables = true;
    } else if (std::strcmp(argv[a], "--record") == 0 && a + 2 < argc) {
      recordName = argv[a + 1];
      recordPath = argv[a + 2];
      a += 2;
    } else {
      std::printf("unknown argument '%s'\n", argv[a]);
      return 1;
    }
  }
  model.setSubsteps(substeps);
  if (!model.init()) {
    std::printf("init failed\n");
    return 1;
  }
  double checksum = 0.0;
  const double h = model.stepSize();
  const auto period = [&](long n) {
    if constexpr (M::kNumInputs == 4) {
      // The measurement lags the reference a little (the same formula as the hand-written run).
      const double t = static_cast<double>(n) * h;
      const double deg = 3.14159265358979323846 / 180.0, wr = 2.0 * 3.14159265358979323846 * 0.25;
      model.setInput(0, (40.0 - 30.0 * std::cos(wr * (t - 0.02))) * deg);
      model.setInput(1, 30.0 * wr * std::sin(wr * (t - 0.02)) * deg);
      model.setInput(2, 4e5 + 2e3 * std::sin(wr * t));
      model.setInput(3, 4e5 - 2e3 * std::sin(wr * t));
    }
    model.step();
    double sum = 0.0;
    for (int k = 0; k < M::kNumOutputs; ++k) sum += (k + 1.0) * model.output(k);
    if (readVariables) model.variables(values);
    if (n <= steps) checksum += sum;
  };
  if (!recordName.empty()) return record(steps, recordName, recordPath, period) ? 0 : 1;
  const pneumo::bench::StepTimes times =
      pneumo::bench::timeSteps(steps, std::min(steps, 200000L), period);
  pneumo::bench::printTimes(times, steps, checksum, model.stats().unconverged);
  return 0;
}
