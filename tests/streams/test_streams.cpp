// Stream variables: inStream() of two-port connections, the mixing rule at a
// three-way junction, actualStream(), and unconnected stream connectors.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace pneumo {
namespace {

// The last row of a run, by column name.
class LastRow : public sim::RowSink {
 public:
  void header(const std::vector<std::string>& names) override { names_ = names; }
  void row(double, const std::vector<double>& values) override {
    for (std::size_t i = 0; i < values.size(); ++i) last[names_[i]] = values[i];
  }
  std::map<std::string, double> last;

 private:
  std::vector<std::string> names_;
};

std::map<std::string, double> runJunction() {
  lang::SourceManager sources;
  structure::CompiledModel model = structure::compileStructure(
      flattenFile(sources, std::string(PNEUMO_SOURCE_DIR) + "/tests/streams/Junction.mo", {}));
  LastRow sink;
  sim::SimulationOptions options;
  options.stop = 0.01;
  sim::simulate(model, options, sink);
  return sink.last;
}

TEST(Streams, JunctionMixesInflowsWeightedByMassFlow) {
  std::map<std::string, double> r = runJunction();
  // Flows: a carries k_a (3 - 1)/... solved by the model; the mix is weighted by the inflows.
  double ma = r.at("a.port_a.m_flow"), mb = r.at("b.port_a.m_flow");
  ASSERT_GT(ma, 0.0);
  ASSERT_GT(mb, 0.0);
  double mix = (ma * 100 + mb * 300) / (ma + mb);
  EXPECT_NEAR(r.at("c.port_b.h_outflow"), mix, 1e-9 * mix);
  EXPECT_NEAR(r.at("sink.h_in"), mix, 1e-9 * mix);
  // actualStream at c's outlet (flow leaving c): c's own outflow value.
  EXPECT_NEAR(r.at("c.h_seen_b"), mix, 1e-9 * mix);
}

TEST(Streams, UpstreamSourceSeesTheOtherInflowAtTheJunction) {
  std::map<std::string, double> r = runJunction();
  // From s1 looking downstream: at the junction only b's flow enters, so it sees 300.
  EXPECT_NEAR(r.at("s1.h_in"), 300.0, 1e-6);
}

TEST(Streams, TwoPortConnectionPassesTheValueThrough) {
  lang::SourceManager sources;
  const std::string text = R"mo(
connector Port
  Real p;
  flow Real m_flow;
  stream Real h_outflow;
end Port;
model End
  parameter Real p0 = 1;
  parameter Real h0 = 1;
  Port port;
  Real seen;
equation
  port.p = p0;
  port.h_outflow = h0;
  seen = inStream(port.h_outflow);
end End;
model Alone
  Port port;
  Real seen;
equation
  port.h_outflow = 42;
  port.p = 1;
  seen = inStream(port.h_outflow);
end Alone;
model Two
  End left(p0 = 2, h0 = 10), right(p0 = 1, h0 = 20);
  Alone single;
equation
  connect(left.port, right.port);
end Two;
)mo";
  flat::Model flat = flattenText(sources, "two.mo", text, {});
  // inStream on one side is exactly the other side's outflow; unconnected, its own.
  std::string text2 = flat.toText();
  EXPECT_NE(text2.find("left.seen = right.port.h_outflow"), std::string::npos) << text2;
  EXPECT_NE(text2.find("right.seen = left.port.h_outflow"), std::string::npos) << text2;
  EXPECT_NE(text2.find("single.seen = single.port.h_outflow"), std::string::npos) << text2;
}

}  // namespace
}  // namespace pneumo
