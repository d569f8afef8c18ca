// A whole simulation with pneumo's vector kernels writes the same rows bit for bit as with
// SUNDIALS' own: the open-loop knee rig (12 unknowns, the algebraic ones out of the error test,
// valve events) and the three-way volume chain (algebraic unknowns in the error test).
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/cli/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"
#include "tests/support/table_sink.h"

namespace pneumo {
namespace {

// Every row of the run, values as bits, with the given kernels.
std::vector<std::vector<std::uint64_t>> rows(const structure::CompiledModel& model,
                                             const std::string& kernels, double stop,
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
  const structure::CompiledModel model = structure::compile(flattenFile(
      sources, std::string(PNEUMO_SOURCE_DIR) + "/models/KneeRig/KneeRigOpenLoop.mo", {}));
  const std::vector<std::string> names = {"rig.theta_meas", "rig.flexor.p", "rig.extensor.p",
                                          "rig.valveF.port_A.m_flow"};
  const auto ours = rows(model, "pneumo", 5.0, names);
  const auto library = rows(model, "sundials", 5.0, names);
  ASSERT_EQ(ours.size(), library.size());
  for (std::size_t i = 0; i < ours.size(); ++i) ASSERT_EQ(ours[i], library[i]) << "row " << i;
}

TEST(SimulateKernels, ThreeWayChainRowsAreTheSameBitForBitWithEitherKernels) {
  std::string text = "model Chain\n";
  text +=
      "  Pneumo.Sources.FixedPressure supply(p = 6e5);\n  Pneumo.Sources.FixedPressure exhaust(p = "
      "1e5);\n";
  for (int i = 1; i <= 4; ++i) {
    text += "  Pneumo.Restrictions.OrificeISO6358 orifice_" + std::to_string(i) +
            "(C = 4e-9, b = 0.3);\n";
  }
  for (int i = 1; i <= 3; ++i)
    text += "  Pneumo.Chambers.Volume volume_" + std::to_string(i) + "(V = 1e-5, p_start = 1e5);\n";
  text += "equation\n  connect(supply.port, orifice_1.port_a);\n";
  for (int i = 1; i <= 3; ++i) {
    const std::string s = std::to_string(i), next = std::to_string(i + 1);
    text += "  connect(orifice_" + s + ".port_b, volume_" + s + ".port);\n";
    text += "  connect(volume_" + s + ".port, orifice_" + next + ".port_a);\n";
  }
  text += "  connect(orifice_4.port_b, exhaust.port);\nend Chain;\n";
  lang::SourceManager sources;
  const structure::CompiledModel model =
      structure::compile(flattenText(sources, "chain.mo", text, {}));
  const std::vector<std::string> names = {"volume_1.p", "volume_3.p", "orifice_2.port_a.m_flow"};
  const auto ours = rows(model, "pneumo", 1.0, names);
  const auto library = rows(model, "sundials", 1.0, names);
  ASSERT_EQ(ours.size(), library.size());
  for (std::size_t i = 0; i < ours.size(); ++i) ASSERT_EQ(ours[i], library[i]) << "row " << i;
}

}  // namespace
}  // namespace pneumo
