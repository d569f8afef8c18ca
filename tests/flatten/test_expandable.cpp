// Expandable connectors as signal buses use them (Modelica 3.6, 9.1.3), through the `pneumo`
// binary: a connect() to a declared member keeps it, one to an undeclared member adds it with
// the other side's type, connected buses and sub-buses hold the same members, and declared
// members nothing is connected to are not variables. Closed-form answers: ramps k t through
// the bus into gains.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/command_test.h"

namespace {

const char* kBusLib = R"mo(package BusLib
  connector RealOutput = output Real;
  connector RealInput = input Real;
  connector BooleanOutput = output Boolean;
  expandable connector SubBus
    Real fast;
    Boolean on;
  end SubBus;
  expandable connector Bus
    Real declaredUnused "connected nowhere: not part of the bus";
    Real speed;
    SubBus sub;
  end Bus;
  block Ramp
    parameter Real k = 1;
    RealOutput y;
  equation
    y = k * time;
  end Ramp;
  block Gain
    parameter Real k = 1;
    RealInput u;
    RealOutput y;
  equation
    y = k * u;
  end Gain;
  model Part "writes two signals into its own sub-bus"
    SubBus sub;
    Ramp ramp(k = 3);
    BooleanOutput late;
  equation
    late = time >= 0.5;
    connect(ramp.y, sub.fast);
    connect(late, sub.on);
  end Part;
  model Test
    Bus bus;
    Ramp ramp(k = 2);
    Gain gain(k = 10);
    Gain gain2(k = -1);
    Part part;
    Real fromSub;
    Boolean on;
  equation
    connect(ramp.y, bus.speed);
    connect(bus.speed, gain.u);
    connect(ramp.y, bus.extra) "not declared: added to the bus";
    connect(bus.extra, gain2.u);
    connect(part.sub, bus.sub);
    fromSub = bus.sub.fast;
    on = bus.sub.on;
  end Test;
  model Unconnected "a bus nothing is connected to holds nothing"
    Bus bus;
    Real x(start = 1, fixed = true);
  equation
    der(x) = -x;
  end Unconnected;
  model SubBusToUndeclared
    Bus bus;
    Part part;
  equation
    connect(part.sub, bus.other);
  end SubBusToUndeclared;
end BusLib;
)mo";

class ExpandableConnector : public pneumo::testing::CommandTest {
 protected:
  void SetUp() override {
    CommandTest::SetUp();
    write("BusLib.mo", kBusLib);
  }
};

TEST_F(ExpandableConnector, SignalsGoThroughTheBusAndItsSubBus) {
  ASSERT_EQ(run("simulate BusLib.mo --model BusLib.Test --stop 1 --interval 0.25 "
                "--vars gain.y,gain2.y,bus.extra,fromSub,on,bus.sub.on"),
            0)
      << err_;
  std::istringstream in(out_);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time,gain.y,gain2.y,bus.extra,fromSub,on,bus.sub.on");
  int rows = 0;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 7u) << line;
    const double t = v[0];
    EXPECT_NEAR(v[1], 20 * t, 1e-9) << line;  // 10 * (2 t) through bus.speed
    EXPECT_NEAR(v[2], -2 * t, 1e-9) << line;  // -1 * (2 t) through the added bus.extra
    EXPECT_NEAR(v[3], 2 * t, 1e-9) << line;
    EXPECT_NEAR(v[4], 3 * t, 1e-9) << line;  // part's ramp through the sub-bus
    EXPECT_EQ(v[5], v[6]) << line;
    if (t != 0.5) {
      EXPECT_EQ(v[5], t < 0.5 ? 0.0 : 1.0) << line;
    }
    ++rows;
  }
  // Five output times and the event at 0.5 (its left and right rows).
  EXPECT_EQ(rows, 6);
}

TEST_F(ExpandableConnector, DeclaredMembersNothingIsConnectedToAreNotVariables) {
  ASSERT_EQ(run("flatten BusLib.mo --model BusLib.Test"), 0) << err_;
  EXPECT_EQ(out_.find("declaredUnused"), std::string::npos) << out_;
  EXPECT_NE(out_.find("Real bus.extra;"), std::string::npos) << out_;
  EXPECT_NE(out_.find("Boolean bus.sub.on;"), std::string::npos) << out_;
  EXPECT_NE(out_.find("Boolean part.sub.on;"), std::string::npos) << out_;
  // A bus nothing is connected to: the model is x' = -x alone (balanced, one state).
  ASSERT_EQ(run("check BusLib.mo --model BusLib.Unconnected"), 0) << out_ << err_;
  ASSERT_EQ(run("flatten BusLib.mo --model BusLib.Unconnected"), 0) << err_;
  EXPECT_EQ(out_.find("bus."), std::string::npos) << out_;
}

TEST_F(ExpandableConnector, ASubBusToAnUndeclaredMemberIsRefusedWithTheFix) {
  ASSERT_EQ(run("check BusLib.mo --model BusLib.SubBusToUndeclared"), 1) << out_;
  EXPECT_NE(err_.find("BusLib.mo:63:23: error: connect(): 'bus.other' is not declared in the "
                      "expandable connector 'bus'"),
            std::string::npos)
      << err_;
  EXPECT_NE(err_.find("declare 'other' in BusLib.Bus (a sub-bus)"), std::string::npos) << err_;
}

}  // namespace
