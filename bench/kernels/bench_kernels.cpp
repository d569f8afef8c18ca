// IDA's hot vector operations with SUNDIALS' serial kernels (Debian's build, unoptimised) and
// with pneumo's (engine/sim/serial_kernels.h), in one process, on the vector lengths of the
// knee rig (12), the two-port chain (50) and the three-way chain of 50 volumes (182).
// Compare the two families' times per length: the ratio is the kernels' gain.
#include <benchmark/benchmark.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <memory>
#include <vector>

#include "engine/sim/serial_kernels.h"

namespace {

struct ContextFree {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};

// Seven vectors of length n with fused operations on (as pneumo's IdaSolver sets them), with
// SUNDIALS' kernels or pneumo's.
struct Vectors {
  Vectors(int n, bool ours) {
    SUNContext raw = nullptr;
    SUNContext_Create(nullptr, &raw);
    ctx.reset(raw);
    for (int k = 0; k < 7; ++k) {
      v.emplace_back(N_VNew_Serial(n, ctx.get()));
      N_VEnableFusedOps_Serial(v.back().get(), SUNTRUE);
      if (ours) pneumo::sim::useOptimizedSerialKernels(v.back().get());
      for (int i = 0; i < n; ++i) NV_Ith_S(v.back().get(), i) = 1.0 + 0.01 * (i + k);
    }
    // The mask: every fourth unknown algebraic.
    for (int i = 0; i < n; ++i) NV_Ith_S(v[6].get(), i) = i % 4 == 3 ? 0.0 : 1.0;
  }
  N_Vector operator[](int k) const { return v[k].get(); }
  std::unique_ptr<_SUNContext, ContextFree> ctx;
  std::vector<std::unique_ptr<_generic_N_Vector, VectorFree>> v;
};

// The error test's masked weighted RMS norm.
void maskedNorm(benchmark::State& state, bool ours) {
  Vectors x(static_cast<int>(state.range(0)), ours);
  for (auto _ : state) benchmark::DoNotOptimize(N_VWrmsNormMask(x[0], x[1], x[6]));
}
// The predictor and the interpolation: a combination of six history vectors.
void linearCombination(benchmark::State& state, bool ours) {
  Vectors x(static_cast<int>(state.range(0)), ours);
  double c[6] = {1.0, 0.5, -0.25, 0.125, -0.0625, 0.03125};
  N_Vector X[6] = {x[0], x[1], x[2], x[3], x[4], x[5]};
  for (auto _ : state) {
    N_VLinearCombination(6, c, X, x[6]);
    benchmark::ClobberMemory();
  }
}
// The Newton update: z = a x + b y.
void linearSum(benchmark::State& state, bool ours) {
  Vectors x(static_cast<int>(state.range(0)), ours);
  for (auto _ : state) {
    N_VLinearSum(0.3, x[0], -1.7, x[1], x[2]);
    benchmark::ClobberMemory();
  }
}

void BM_MaskedNorm_Sundials(benchmark::State& s) { maskedNorm(s, false); }
void BM_MaskedNorm_Pneumo(benchmark::State& s) { maskedNorm(s, true); }
void BM_LinearCombination6_Sundials(benchmark::State& s) { linearCombination(s, false); }
void BM_LinearCombination6_Pneumo(benchmark::State& s) { linearCombination(s, true); }
void BM_LinearSum_Sundials(benchmark::State& s) { linearSum(s, false); }
void BM_LinearSum_Pneumo(benchmark::State& s) { linearSum(s, true); }

}  // namespace

BENCHMARK(BM_MaskedNorm_Sundials)->Arg(12)->Arg(50)->Arg(182);
BENCHMARK(BM_MaskedNorm_Pneumo)->Arg(12)->Arg(50)->Arg(182);
BENCHMARK(BM_LinearCombination6_Sundials)->Arg(12)->Arg(50)->Arg(182);
BENCHMARK(BM_LinearCombination6_Pneumo)->Arg(12)->Arg(50)->Arg(182);
BENCHMARK(BM_LinearSum_Sundials)->Arg(12)->Arg(50)->Arg(182);
BENCHMARK(BM_LinearSum_Pneumo)->Arg(12)->Arg(50)->Arg(182);

BENCHMARK_MAIN();
