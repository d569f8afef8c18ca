// Stream variables: inStream() of two-port connections, the mixing rule at a
// three-way junction and at junctions of many members, actualStream(), and unconnected
// stream connectors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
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

// Junction.mo's package P, and a star of n pipes from sources into one junction, an outlet
// pipe to a sink, and a pipe from the junction back into a low-pressure source.
std::string starModel(int n, const std::string& k, const std::string& p0) {
  std::ifstream in(std::string(PNEUMO_SOURCE_DIR) + "/tests/streams/Junction.mo");
  std::stringstream text;
  text << in.rdbuf();
  std::string package = text.str();
  package = package.substr(0, package.find("model Junction"));
  return package + "model Star\n  parameter Integer N = " + std::to_string(n) +
         ";\n  P.Source s[N](p0 = " + p0 +
         ", h0 = {100 + 10*i for i in 1:N});\n  P.Pipe a[N](k = " + k +
         ");\n  P.Source sink(p0 = 1, h0 = 7), low(p0 = 0.5, h0 = 9);\n"
         "  P.Pipe c(k = 5000), back(k = 0.5);\nequation\n  for i in 1:N loop\n"
         "    connect(s[i].port, a[i].port_a);\n    connect(a[i].port_b, c.port_a);\n"
         "  end for;\n  connect(c.port_b, sink.port);\n  connect(back.port_a, c.port_a);\n"
         "  connect(back.port_b, low.port);\nend Star;\n";
}

std::map<std::string, double> runText(const std::string& text) {
  lang::SourceManager sources;
  structure::CompiledModel model =
      structure::compileStructure(flattenText(sources, "star.mo", text, {}));
  LastRow sink;
  sim::SimulationOptions options;
  options.stop = 0.01;
  sim::simulate(model, options, sink);
  return sink.last;
}

// Modelica's mixing rule with the regularised outflows w = (r + sqrt(r^2 + eps^2))/2 that
// pneumo uses (eps = 1e-7): what a member sees is the others' outflows weighted by w.
struct Member {
  double rate;   // outflow into the junction
  double value;  // what it sends out
};
double mixOfOthers(const std::vector<Member>& members, std::size_t self) {
  long double num = 0.0L, den = 0.0L;
  for (std::size_t j = 0; j < members.size(); ++j) {
    if (j == self) continue;
    // For r < 0 in the form without cancellation, eps^2 / (2 (sqrt(r^2 + eps^2) - r)).
    const long double r = members[j].rate, root = std::sqrt(r * r + 1e-14L);
    const long double w = r > 0.0L ? (r + root) / 2.0L : 1e-14L / (2.0L * (root - r));
    num += w * members[j].value;
    den += w;
  }
  return static_cast<double>(num / den);
}

// The star's junction members, in any order: a[i].port_b, c.port_a, back.port_a.
std::vector<Member> starMembers(const std::map<std::string, double>& r, int n) {
  std::vector<Member> members;
  for (int i = 1; i <= n; ++i) {
    const std::string a = "a[" + std::to_string(i) + "]";
    members.push_back({-r.at(a + ".port_b.m_flow"), 100.0 + 10.0 * i});
  }
  members.push_back({-r.at("c.port_a.m_flow"), 7.0});
  members.push_back({-r.at("back.port_a.m_flow"), 9.0});
  return members;
}

TEST(Streams, EveryMemberOfAManyMemberJunctionSeesTheMixOfTheOthers) {
  const int n = 40;
  std::map<std::string, double> r =
      runText(starModel(n, "{1 + i for i in 1:N}", "{3 + i/N for i in 1:N}"));
  std::vector<Member> members = starMembers(r, n);
  for (int i = 1; i <= n; ++i) {
    const std::string a = "a[" + std::to_string(i) + "]";
    ASSERT_GT(members[i - 1].rate, 0.0) << a;
    // a[i] looks back into the junction: the mix of every other inflow.
    const double seen = mixOfOthers(members, static_cast<std::size_t>(i - 1));
    EXPECT_NEAR(r.at(a + ".port_a.h_outflow"), seen, 1e-12 * seen) << a;
  }
  // The outlet and the pipe back to the low source both draw the mix of all inflows.
  ASSERT_LT(members[n].rate, 0.0);
  ASSERT_LT(members[n + 1].rate, 0.0);
  const double all = mixOfOthers(members, static_cast<std::size_t>(n));
  EXPECT_NEAR(r.at("sink.h_in"), all, 1e-12 * all);
  EXPECT_NEAR(r.at("low.h_in"), mixOfOthers(members, static_cast<std::size_t>(n + 1)), 1e-12 * all);
}

TEST(Streams, TheOthersOfAMemberCarryingNearlyAllTheFlowKeepTheirDigits) {
  // a[1] carries 1e7 times the flow of each other inflow: what it sees must come from the
  // small flows alone, which a sum minus its own term would round away (relative 1e-9).
  const int n = 3;
  std::map<std::string, double> r = runText(starModel(
      n, "{if i == 1 then 1e9 else 1e-6 for i in 1:N}", "{if i == 1 then 3 else 5 for i in 1:N}"));
  std::vector<Member> members = starMembers(r, n);
  ASSERT_GT(members[0].rate, 1e6 * members[1].rate);
  const double seen = mixOfOthers(members, 0);
  EXPECT_NEAR(seen, 125.0, 1e-6);  // the two small inflows at 120 and 130, equal
  EXPECT_NEAR(r.at("a[1].port_a.h_outflow"), seen, 1e-13 * seen);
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
