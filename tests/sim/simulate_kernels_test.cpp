// A whole simulation with pneumo's vector kernels writes the same rows bit for bit as with
// SUNDIALS' own: the open-loop knee rig (12 states, the time events of its valve commands) and
// a three-way volume chain (a torn loop: algebraic unknowns beside the states).
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"
#include "tests/support/volume_chain.h"

namespace pneumo {
namespace {

// Every row of the run, values as bits, with the given kernels.
std::vector<std::vector<std::uint64_t>> rows(const structure::CompiledModel& model,
                                             sim::VectorKernels kernels, double stop,
                                             const std::vector<std::string>& names) {
  sim::SimulationOptions options;
  options.stop = stop;
  options.interval = 1e-2;
  options.rtol = 1e-6;
  options.vectorKernels = kernels;
  testing::TableSink sink;
  const sim::SimulationResult result = sim::simulate(model, options, sink);
  EXPECT_GT(result.stats.steps, 100) << "too short a run to exercise IDA";
  std::vector<std::vector<std::uint64_t>> bits;
  for (std::size_t i = 0; i < sink.times().size(); ++i) {
    std::vector<std::uint64_t> row = {std::bit_cast<std::uint64_t>(sink.times()[i])};
    for (const std::string& name : names)
      row.push_back(std::bit_cast<std::uint64_t>(sink.column(name)[i]));
    bits.push_back(row);
  }
  return bits;
}

TEST(SimulateKernels, KneeRigRowsAreTheSameBitForBitWithEitherKernels) {
  lang::SourceManager sources;
  const structure::CompiledModel model = structure::compileStructure(flattenFile(
      sources, std::string(PNEUMO_SOURCE_DIR) + "/models/KneeRig/KneeRigOpenLoop.mo", {}));
  const std::vector<std::string> names = {"rig.theta_meas", "rig.flexor.p", "rig.extensor.p",
                                          "rig.valveF.port_A.m_flow"};
  const auto ours = rows(model, sim::VectorKernels::Pneumo, 5.0, names);
  const auto library = rows(model, sim::VectorKernels::Sundials, 5.0, names);
  ASSERT_EQ(ours.size(), library.size());
  for (std::size_t i = 0; i < ours.size(); ++i) ASSERT_EQ(ours[i], library[i]) << "row " << i;
}

TEST(SimulateKernels, ThreeWayChainRowsAreTheSameBitForBitWithEitherKernels) {
  lang::SourceManager sources;
  const structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "chain.mo", testing::volumeChain(3), {}));
  const std::vector<std::string> names = {"volume_1.p", "volume_3.p", "orifice_2.port_a.m_flow"};
  const auto ours = rows(model, sim::VectorKernels::Pneumo, 1.0, names);
  const auto library = rows(model, sim::VectorKernels::Sundials, 1.0, names);
  ASSERT_EQ(ours.size(), library.size());
  for (std::size_t i = 0; i < ours.size(); ++i) ASSERT_EQ(ours[i], library[i]) << "row " << i;
}

}  // namespace
}  // namespace pneumo
