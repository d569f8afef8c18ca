// The cost of one residual, Jacobian and root-function call of a model, interpreted (the tape)
// and native (simulate --compile), at the model's initial values: what separates pneumo's two
// modes from each other and from a hand-written residual. Google Benchmark; the model comes from
// the command line (default: the knee rig), e.g.
//   bench_residual models/KneeRig/KneeRigOpenLoop.mo --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "codegen/native_tapes.h"
#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace {

// The model under test, its DAE at the initial values, and its native tapes.
struct Subject {
  pneumo::lang::SourceManager sources;
  std::unique_ptr<pneumo::structure::CompiledModel> model;
  std::unique_ptr<pneumo::sim::DaeRun> dae;
  std::unique_ptr<pneumo::codegen::NativeTapes> native;
  std::vector<double> y, yp, out;
};

Subject& subject() {
  static Subject s;
  return s;
}

void load(const std::string& file) {
  Subject& s = subject();
  s.model = std::make_unique<pneumo::structure::CompiledModel>(
      pneumo::structure::compileStructure(pneumo::flattenFile(s.sources, file, {})));
  s.dae = std::make_unique<pneumo::sim::DaeRun>(*s.model,
                                                     pneumo::sim::parameterValues(*s.model, {}));
  s.y = s.dae->initialY();
  s.yp.assign(s.y.size(), 0.0);
  s.out.assign(std::max(s.model->jacobianTape.numOutputs(), s.y.size()) +
                   s.model->events.crossingTape.numOutputs() + 1,
               0.0);
  s.native = pneumo::codegen::NativeTapes::build(*s.model);
}

// Interpreted, or with the native functions.
void useNative(bool native) {
  Subject& s = subject();
  s.dae->useNative(native ? s.native->functions() : pneumo::sim::NativeFunctions{});
}

// Times call(dae) in the mode of argument 0 (0: the tape interpreter, 1: native code).
template <typename Call>
void timeCalls(benchmark::State& state, Call call) {
  Subject& s = subject();
  useNative(state.range(0) != 0);
  for (auto _ : state) {
    call(*s.dae, s);
    benchmark::DoNotOptimize(s.out.data());
  }
}

void residual(benchmark::State& state) {
  timeCalls(state, [](pneumo::sim::DaeRun& dae, Subject& s) {
    dae.residual(0.0, s.y.data(), s.yp.data(), s.out.data());
  });
}

void jacobian(benchmark::State& state) {
  timeCalls(state, [](pneumo::sim::DaeRun& dae, Subject& s) {
    dae.jacobian(0.0, s.y.data(), s.yp.data(), 1e3, s.out.data());
  });
}

void roots(benchmark::State& state) {
  timeCalls(state, [](pneumo::sim::DaeRun& dae, Subject& s) {
    dae.roots(0.0, s.y.data(), s.yp.data(), s.out.data());
  });
}

}  // namespace

// Argument 0: the tape interpreter; 1: native code.
BENCHMARK(residual)->ArgName("native")->Arg(0)->Arg(1);
BENCHMARK(jacobian)->ArgName("native")->Arg(0)->Arg(1);
BENCHMARK(roots)->ArgName("native")->Arg(0)->Arg(1);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const std::string file =
      argc > 1 ? argv[1] : PNEUMO_SOURCE_DIR "/models/KneeRig/KneeRigOpenLoop.mo";
  try {
    load(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_residual: %s: %s\n", file.c_str(), e.what());
    return 1;
  }
  std::printf("model %s: %zu unknowns, residual tape %zu instructions (%zu on parameters alone)\n",
              file.c_str(), subject().y.size(), subject().model->residualTape.instructions().size(),
              subject().model->residualTape.numInvariant());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
