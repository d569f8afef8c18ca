// Times step() of a generated model (bench/run_codegen.sh): one period as the rig's loop runs
// it (set the device inputs, step, read the variables), timed one by one over N steps.
// Prints "median_ns=... max_ns=... steps=... checksum=..." (checksum: the sum of (k + 1) times
// output k, to compare with the hand-written step). MODEL_NS and MODEL_HEADER name the model. A
// model with 4 inputs is the knee controller (angle, velocity, two pressures): it gets a synthetic
// measurement near its reference; a model without inputs runs on its own.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include MODEL_HEADER

namespace {
using M = MODEL_NS::Model;
M model;
double values[M::kNumVariables > 0 ? M::kNumVariables : 1];
}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 1000000;
  const int substeps = argc > 2 ? std::atoi(argv[2]) : 1;
  model.setSubsteps(substeps);
  if (!model.init()) {
    std::printf("init failed\n");
    return 1;
  }
  std::vector<long> ns(static_cast<std::size_t>(steps));
  double checksum = 0.0;
  const double h = model.stepSize();
  for (long n = 1; n <= steps; ++n) {
    const auto start = std::chrono::steady_clock::now();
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
    model.variables(values);
    const auto stop = std::chrono::steady_clock::now();
    ns[static_cast<std::size_t>(n - 1)] =
        std::chrono::duration_cast<std::chrono::nanoseconds>(stop - start).count();
    for (int k = 0; k < M::kNumOutputs; ++k) checksum += (k + 1.0) * values[M::kOutputVariables[k]];
  }
  std::vector<long> sorted = ns;
  std::nth_element(sorted.begin(), sorted.begin() + steps / 2, sorted.end());
  const long median = sorted[static_cast<std::size_t>(steps / 2)];
  const long worst = *std::max_element(ns.begin(), ns.end());
  std::printf("median_ns=%ld max_ns=%ld steps=%ld checksum=%.17g unconverged=%ld\n", median, worst,
              steps, checksum, model.stats().unconverged);
  return 0;
}
