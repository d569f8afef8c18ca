// Hand-written IDA + KLU baseline of the volume chain: supply -> orifice_1 -> volume_1 ->
// orifice_2 -> ... -> volume_N -> orifice_{N+1} -> exhaust, with a tridiagonal Jacobian.
// These are the library's equations with its isothermal volumes: every gas in the chain is
// at T, so the stream enthalpies are all cp*T and each orifice's upstream temperature is T,
// whether the model takes it from the mixed streams (useStreamTemperature = true, the
// default) or as its constant T (false). The enthalpies are therefore not unknowns here.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "ida_support.h"
#include "orifice_iso6358.h"

namespace {

using pneumo::bench::kR;
using pneumo::bench::OrificeFlow;
using pneumo::bench::OrificeIso6358;
using pneumo::bench::OrificeParams;

// Physical parameters of the chain.
struct ChainParams {
  int N = 50;             // number of volumes
  double V = 1e-5;        // m3, each volume
  double pStart = 1e5;    // Pa, initial pressure of every volume
  double pSupply = 6e5;   // Pa
  double pExhaust = 1e5;  // Pa
};

// With 0-based i, p_i = volume_{i+1}.p: der(p_i) = R T / V * (w_i - w_{i+1}), where w_k is the
// mass flow of orifice_{k+1} and the supply and exhaust close the two ends.
class ChainModel {
 public:
  ChainModel(const ChainParams& chain, const OrificeParams& orifice)
      : chain_(chain), orifice_(orifice), gain_(kR * orifice.T / chain.V), flows_(chain.N + 1) {}

  int size() const { return chain_.N; }
  int nonZeros() const { return 3 * chain_.N - 2; }
  const OrificeIso6358& orifice() const { return orifice_; }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (int i = 1; i <= chain_.N; ++i) out.push_back("volume_" + std::to_string(i) + ".p");
    return out;
  }
  std::vector<double> initialState() const { return std::vector<double>(chain_.N, chain_.pStart); }

  void rhs(const double* p, double* dpdt) const {
    const int n = chain_.N;
    double upstream = chain_.pSupply;
    double wIn = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double downstream = i < n ? p[i] : chain_.pExhaust;
      const double w = orifice_.massFlow(upstream, downstream);
      if (i > 0) dpdt[i - 1] = gain_ * (wIn - w);
      wIn = w;
      upstream = downstream;
    }
  }

  // Column j of cj I - df/dp holds rows j-1, j, j+1 (CSC, rows ascending).
  void jacobian(const double* p, double cj, sunindextype* colPtr, sunindextype* rowIdx,
                double* values) const {
    const int n = chain_.N;
    for (int k = 0; k <= n; ++k) {
      const double pa = k == 0 ? chain_.pSupply : p[k - 1];
      const double pb = k == n ? chain_.pExhaust : p[k];
      flows_[k] = orifice_.flowAndDerivatives(pa, pb);
    }
    sunindextype nz = 0;
    for (int j = 0; j < n; ++j) {
      colPtr[j] = nz;
      // dF_{j-1}/dp_j = R T / V * dw_j/dpb (w_j leaves volume j-1).
      if (j > 0) {
        rowIdx[nz] = j - 1;
        values[nz++] = gain_ * flows_[j].dPb;
      }
      // dF_j/dp_j = cj - R T / V * (dw_j/dpb - dw_{j+1}/dpa).
      rowIdx[nz] = j;
      values[nz++] = cj - gain_ * (flows_[j].dPb - flows_[j + 1].dPa);
      // dF_{j+1}/dp_j = -R T / V * dw_{j+1}/dpa (w_{j+1} enters volume j+1).
      if (j + 1 < n) {
        rowIdx[nz] = j + 1;
        values[nz++] = -gain_ * flows_[j + 1].dPa;
      }
    }
    colPtr[n] = nz;
  }

 private:
  ChainParams chain_;
  OrificeIso6358 orifice_;
  double gain_;  // R T / V
  // Per-orifice flows and derivatives, scratch space of jacobian().
  mutable std::vector<OrificeFlow> flows_;
};

// States for the self-check: initial, a falling profile and a ragged one with reverse flows.
std::vector<std::vector<double>> checkStates(const ChainParams& c) {
  std::vector<std::vector<double>> states(3, std::vector<double>(c.N));
  for (int i = 0; i < c.N; ++i) {
    const double s = (i + 1.0) / (c.N + 1.0);
    states[0][i] = c.pStart;
    states[1][i] = c.pSupply + s * (c.pExhaust - c.pSupply) * 0.98;
    states[2][i] = 3e5 + 1.5e5 * std::sin(1.7 * i) + (i % 3 == 0 ? 20.0 : 0.0);
  }
  return states;
}

}  // namespace

int main(int argc, char** argv) {
  pneumo::bench::SolverOptions solver;
  OrificeParams orifice;
  ChainParams chain;
  // By 2 s every volume has risen by at least 10% and the chain is still far from steady.
  solver.stop = 2.0;
  pneumo::bench::OptionParser parser("bench_chain_handwritten");
  parser.addCommon(&solver, &orifice);
  parser.add("--N", &chain.N, "number of volumes");
  parser.add("--V", &chain.V, "volume of each chamber, m3");
  parser.add("--p-start", &chain.pStart, "initial pressure of the volumes, Pa");
  parser.add("--p-supply", &chain.pSupply, "supply pressure, Pa");
  parser.add("--p-exhaust", &chain.pExhaust, "exhaust pressure, Pa");
  if (!parser.parse(argc, argv)) return 2;
  if (chain.N < 1) {
    std::fprintf(stderr, "bench_chain_handwritten: --N must be at least 1\n");
    return 2;
  }

  try {
    const ChainModel model(chain, orifice);
    if (solver.checkJacobian) {
      return pneumo::bench::runJacobianCheck(model, model.orifice(), checkStates(chain));
    }
    pneumo::bench::simulate(model, solver);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_chain_handwritten: %s\n", e.what());
    return 1;
  }
  return 0;
}
