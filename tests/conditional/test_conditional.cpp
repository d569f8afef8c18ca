// Conditional components ('Type c if condition;'): a conditional heat port and a support flange
// in the MSL's style (internalSupport, with a 'fixed' ground when the support is off), each on
// and off against its closed-form answer; connect() to a removed component (and to a connector
// inside one) vanishing; the condition's parameter refused by the API's override and by
// `--set` (exit code 1, a message saying it is structural and how to write the variant);
// conditions that are no parameter expression or no Boolean, with file:line:col.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pneumo/model.h"

namespace pneumo {
namespace {

namespace fs = std::filesystem;

// A small library: a heat source with an optional heat port (held at T_fixed without one), a
// heat capacity, and 1-D mechanics with a spring whose support is optional.
const char* kLibrary = R"mo(package Cond
  connector HeatPort
    Real T;
    flow Real Q_flow;
  end HeatPort;
  model Source "dissipates P into its heat port, or into a fixed temperature without one"
    parameter Boolean useHeatPort = false;
    parameter Real P = 100;
    parameter Real T_fixed = 300;
    HeatPort heatPort(T = T_heatPort, Q_flow = -P) if useHeatPort;
    Real T_heatPort;
  equation
    if not useHeatPort then
      T_heatPort = T_fixed;
    end if;
  end Source;
  model Capacity
    parameter Real C = 50;
    Real T(start = 300, fixed = true);
    HeatPort port;
  equation
    port.T = T;
    C*der(T) = port.Q_flow;
  end Capacity;
  connector Flange
    Real s;
    flow Real f;
  end Flange;
  model Fixed
    parameter Real s0 = 0;
    Flange flange;
  equation
    flange.s = s0;
  end Fixed;
  model InternalSupport
    input Real f;
    Flange flange;
  equation
    flange.f = f;
  end InternalSupport;
  model Spring "a spring from its flange to its support, or to the ground without one"
    parameter Real c = 100;
    Flange flange;
    Flange support if useSupport;
    parameter Boolean useSupport = false;
  protected
    InternalSupport internalSupport(f = -flange.f);
    Fixed fixed if not useSupport;
  equation
    connect(support, internalSupport.flange);
    connect(internalSupport.flange, fixed.flange);
    flange.f = c*(flange.s - internalSupport.flange.s);
  end Spring;
  model Mass
    parameter Real M = 1;
    Real s(start = 0.5, fixed = true);
    Real v(start = 0, fixed = true);
    Flange flange;
  equation
    flange.s = s;
    der(s) = v;
    M*der(v) = flange.f;
  end Mass;
end Cond;

model Heating
  parameter Boolean withPort = true;
  Cond.Source source(useHeatPort = withPort);
  Cond.Capacity capacity;
equation
  connect(source.heatPort, capacity.port);
end Heating;

model HeatingOff
  extends Heating(withPort = false);
end HeatingOff;

model Oscillator
  parameter Boolean withHousing = true;
  Cond.Spring spring(useSupport = withHousing);
  Cond.Mass mass;
  Cond.Fixed housing(s0 = 0.1);
equation
  connect(spring.flange, mass.flange);
  connect(spring.support, housing.flange);
end Oscillator;

model OscillatorOff
  extends Oscillator(withHousing = false);
end OscillatorOff;
)mo";

double valueAt(const Model& m, const std::string& name, double t) {
  SimulationResult r =
      m.simulate({.stop = t, .interval = t / 4, .rtol = 1e-9, .atol = 1e-9, .variables = {name}});
  return r.table.column(name).back();
}

Model load(const std::string& model) {
  return Model::fromString(kLibrary, "Cond.mo", ModelOptions{.modelName = model});
}

std::vector<std::string> names(const Model& m) {
  std::vector<std::string> out;
  for (const VariableInfo& v : m.variables()) out.push_back(v.name);
  return out;
}

bool has(const std::vector<std::string>& list, const std::string& name) {
  return std::find(list.begin(), list.end(), name) != list.end();
}

// With the port, the capacity takes P: C dT/dt = P, T(1) = 300 + 100/50 = 302; the source's
// port temperature is the capacity's. Without it, the connect() vanishes, the capacity's port
// is unconnected (no heat flow) and T stays 300; the source is held at T_fixed.
TEST(Conditional, HeatPortOnAndOff) {
  Model on = load("Heating");
  EXPECT_NEAR(valueAt(on, "capacity.T", 1.0), 302.0, 1e-6);
  EXPECT_NEAR(valueAt(on, "source.T_heatPort", 1.0), 302.0, 1e-6);
  EXPECT_TRUE(has(names(on), "source.heatPort.Q_flow"));

  Model off = load("HeatingOff");
  EXPECT_NEAR(valueAt(off, "capacity.T", 1.0), 300.0, 1e-9);
  EXPECT_NEAR(valueAt(off, "source.T_heatPort", 1.0), 300.0, 1e-9);
  EXPECT_FALSE(has(names(off), "source.heatPort.T"));
  EXPECT_FALSE(has(names(off), "source.heatPort.Q_flow"));
}

// m s'' = -c (s - s_support), s(0) = 0.5, w = sqrt(c/m) = 10: s(t) = d + (0.5 - d) cos(10 t),
// with d = 0.1 (the housing) when the support is on, and d = 0 (the spring's own ground) off.
// Off, spring.support and its connect() to the housing are gone, and so is the connect() to
// the ground 'fixed' when it is on.
TEST(Conditional, SupportFlangeOnAndOffInTheMslStyle) {
  const double t = 1.0;
  Model on = load("Oscillator");
  EXPECT_NEAR(valueAt(on, "mass.s", t), 0.1 + 0.4 * std::cos(10 * t), 1e-6);
  std::vector<std::string> onNames = names(on);
  EXPECT_TRUE(has(onNames, "spring.support.s"));
  EXPECT_FALSE(has(onNames, "spring.fixed.flange.s"));

  Model off = load("OscillatorOff");
  EXPECT_NEAR(valueAt(off, "mass.s", t), 0.5 * std::cos(10 * t), 1e-6);
  std::vector<std::string> offNames = names(off);
  EXPECT_FALSE(has(offNames, "spring.support.s"));
  EXPECT_TRUE(has(offNames, "spring.fixed.flange.s"));
  // The housing, now connected to nothing, has no force.
  EXPECT_NEAR(valueAt(off, "housing.flange.f", t), 0.0, 1e-12);
}

// The kept component keeps its declared place among its siblings (variable order).
TEST(Conditional, KeptComponentsKeepTheirDeclaredOrder) {
  std::vector<std::string> n = names(load("Oscillator"));
  auto at = [&](const std::string& name) {
    return std::find(n.begin(), n.end(), name) - n.begin();
  };
  EXPECT_LT(at("spring.flange.s"), at("spring.support.s"));
  EXPECT_LT(at("spring.support.s"), at("spring.useSupport"));
}

std::string errorOf(const std::string& text, const std::string& model = "") {
  try {
    Model::fromString(text, "Bad.mo", ModelOptions{.modelName = model});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Conditional, TheConditionsParameterIsRefusedByTheApi) {
  Model m = load("Heating");
  try {
    m.setParameter("withPort", 0);
    FAIL() << "withPort was set";
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("'withPort' decides whether the conditional component 'source.heatPort' "
                       "exists, so it is structural"),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("model HeatingVariant extends Heating(withPort = false); end "
                       "HeatingVariant;"),
              std::string::npos)
        << msg;
  }
  // A nested one gets the nested modifier.
  try {
    m.setParameter("source.useHeatPort", 1);
    FAIL() << "source.useHeatPort was set";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("extends Heating(source(useHeatPort = true))"),
              std::string::npos)
        << e.what();
  }
  // The other parameters stay settable.
  m.setParameter("source.P", 50);
  EXPECT_NEAR(valueAt(m, "capacity.T", 1.0), 301.0, 1e-6);
}

TEST(Conditional, ConditionThatIsAVariableIsAnErrorAtItsPlace) {
  std::string msg = errorOf(R"mo(model Bad
  connector Pin
    Real v;
    flow Real i;
  end Pin;
  Boolean on = time > 0.5;
  Pin p if on;
end Bad;
)mo");
  EXPECT_NE(msg.find("Bad.mo:7:12: error: the condition of the conditional component 'p' must be "
                     "a parameter expression, but 'on' is a variable"),
            std::string::npos)
      << msg;
}

TEST(Conditional, ConditionThatIsNotBooleanIsAnError) {
  std::string msg = errorOf(R"mo(model Bad
  parameter Real k = 2;
  Real x if k + 1;
end Bad;
)mo");
  EXPECT_NE(msg.find("Bad.mo:3:15: error: the condition of the conditional component 'x' must be "
                     "a Boolean parameter expression"),
            std::string::npos)
      << msg;
}

// A removed component may be named only by connect(): elsewhere the error says it is removed.
TEST(Conditional, ReferenceToARemovedComponentOutsideConnectIsAnError) {
  std::string msg = errorOf(R"mo(model Bad
  parameter Boolean use = false;
  Real x if use;
  Real y;
equation
  y = x;
end Bad;
)mo");
  EXPECT_NE(msg.find("Bad.mo:6:7: error: unknown variable 'x': "), std::string::npos) << msg;
  EXPECT_NE(msg.find("'x' is a conditional component whose condition is false"), std::string::npos)
      << msg;
}

// The condition may use a parameter declared after the component, and one of an enclosing
// model passed down by a modifier; nested conditional components inside a kept one.
TEST(Conditional, ConditionsSeeLaterAndOuterParameters) {
  Model m = Model::fromString(R"mo(package P
  model Inner
    parameter Boolean deep = true;
    Real a = 1 if deep;
    Real b = 2 if not deep;
  end Inner;
  model Box
    Inner inner1(deep = flag) if present;
    parameter Boolean present = true;
    parameter Boolean flag = false;
  end Box;
end P;
model Top
  P.Box box(flag = 2 > 1);
  P.Box gone(present = false);
end Top;
)mo",
                              "P.mo");
  std::vector<std::string> n = names(m);
  EXPECT_TRUE(has(n, "box.inner1.a"));
  EXPECT_FALSE(has(n, "box.inner1.b"));
  EXPECT_FALSE(has(n, "gone.inner1.a"));
  EXPECT_NEAR(valueAt(m, "box.inner1.a", 1.0), 1.0, 0);
}

// `pneumo simulate --set` on the condition's parameter: exit code 1, and the message.
TEST(Conditional, SetOnTheConditionIsRefusedByTheCommandLine) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path dir = fs::temp_directory_path() /
                 ("pneumo_conditional_" + std::to_string(getpid()) + "_" + info->name());
  fs::create_directories(dir);
  std::ofstream(dir / "Cond.mo") << kLibrary;
  std::string cmd = "cd '" + dir.string() +
                    "' && '" PNEUMO_EXE
                    "' simulate Cond.mo --model Heating --set withPort=0 -o out.csv 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t k = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, k);
  int status = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;
  EXPECT_NE(out.find("error: --set withPort: 'withPort' decides whether the conditional "
                     "component 'source.heatPort' exists, so it is structural"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("extends Heating(withPort = false)"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pneumo
