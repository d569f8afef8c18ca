// inner / outer elements: an outer resolved to the nearest enclosing inner at two levels of
// nesting (and shadowed by a nearer one), 'inner outer', against closed-form answers; an outer
// without an inner (an error), and with a class that allows a default inner
// (missingInnerMessage: a warning and one default inner at the top); an inner that does not
// fit the outer's type.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "pneumo/flat_model.h"
#include "pneumo/model.h"

namespace pneumo {
namespace {

// A body relaxes to the ambient temperature with time constant tau: from T(0) = 350,
// T(t) = Ta + (350 - Ta) exp(-t/tau).
const char* kLibrary = R"mo(package IO
  model Ambient
    parameter Real T = 290;
    Real T_seen "an equation of the inner, which must exist once";
  equation
    T_seen = T;
  end Ambient;
  model Body
    outer Ambient ambient;
    parameter Real tau = 2;
    Real T(start = 350, fixed = true);
  equation
    tau*der(T) = ambient.T - T;
  end Body;
  model Room
    Body b1;
  end Room;
  model Wing "its own ambient, nearer to its rooms than the house's"
    inner Ambient ambient(T = 270);
    Room room;
  end Wing;
  model Zone "an inner for what it holds, the house's ambient for itself"
    inner outer Ambient ambient(T = 310);
    Body b;
    Real outside = ambient.T;
  end Zone;
  model Environment
    parameter Real T = 280;
    annotation(missingInnerMessage = "No 'environment' component is defined: 280 K is used");
  end Environment;
  model Probe
    outer Environment environment;
    Real T(start = 350, fixed = true);
    Real warm = T if environment.T > 300 "a condition that reads the (default) inner";
    Real cool = T if environment.T < 300;
  equation
    2*der(T) = environment.T - T;
  end Probe;
  model Other
    parameter Real p = 1;
  end Other;
end IO;

model House
  inner IO.Ambient ambient(T = 300);
  IO.Room room;
  IO.Wing wing;
  IO.Zone zone;
end House;

model Lonely
  IO.Room room;
end Lonely;

model Probes
  IO.Probe p1;
  IO.Probe p2;
end Probes;

model Misfit
  inner IO.Other ambient;
  IO.Room room;
end Misfit;
)mo";

double valueAt(const Model& m, const std::string& name, double t) {
  SimulationResult r =
      m.simulate({.stop = t, .interval = t / 4, .rtol = 1e-9, .atol = 1e-9, .variables = {name}});
  return r.table.column(name).back();
}

std::vector<std::string> names(const Model& m) {
  std::vector<std::string> out;
  for (const VariableInfo& v : m.variables()) out.push_back(v.name);
  return out;
}

bool has(const std::vector<std::string>& list, const std::string& name) {
  return std::find(list.begin(), list.end(), name) != list.end();
}

std::string errorOf(const std::string& model) {
  try {
    FlatModel::fromString(kLibrary, "IO.mo", ModelOptions{.modelName = model});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(InnerOuter, NearestEnclosingInnerAtTwoLevels) {
  Model m = Model::fromString(kLibrary, "IO.mo", ModelOptions{.modelName = "House"});
  const double decay = std::exp(-0.5);  // t = 1, tau = 2
  // room.b1 -> room -> House: the house's ambient, two levels up.
  EXPECT_NEAR(valueAt(m, "room.b1.T", 1.0), 300 + 50 * decay, 1e-6);
  // wing.room.b1 -> wing.room -> wing: the wing's own ambient is nearer.
  EXPECT_NEAR(valueAt(m, "wing.room.b1.T", 1.0), 270 + 80 * decay, 1e-6);
  // inner outer: zone.b sees the zone's inner part, the zone itself the house's.
  EXPECT_NEAR(valueAt(m, "zone.b.T", 1.0), 310 + 40 * decay, 1e-6);
  EXPECT_NEAR(valueAt(m, "zone.outside", 1.0), 300, 1e-9);
  // The outer elements have no variables of their own; the inners have theirs once.
  std::vector<std::string> n = names(m);
  EXPECT_TRUE(has(n, "ambient.T_seen"));
  EXPECT_TRUE(has(n, "wing.ambient.T_seen"));
  EXPECT_TRUE(has(n, "zone.ambient.T_seen"));
  EXPECT_FALSE(has(n, "room.b1.ambient.T"));
  EXPECT_FALSE(has(n, "zone.b.ambient.T"));
}

TEST(InnerOuter, OuterWithoutInnerIsAnError) {
  std::string msg = errorOf("Lonely");
  EXPECT_NE(msg.find("IO.mo:9:19: error: 'room.b1.ambient' is declared 'outer', but no "
                     "enclosing model declares an 'inner' element 'ambient'; add 'inner Ambient "
                     "ambient;' to the model that holds it"),
            std::string::npos)
      << msg;
}

TEST(InnerOuter, MissingInnerMessageGivesAWarningAndOneDefaultInner) {
  FlatModel flat = FlatModel::fromString(kLibrary, "IO.mo", ModelOptions{.modelName = "Probes"});
  std::vector<Diagnostic> warnings = flat.warnings();
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].formatted.find(
                "warning: 'p1.environment' is declared 'outer' and no enclosing model declares "
                "an 'inner' element 'environment'; a default 'inner Environment environment' "
                "is added to the top model. The class says: No 'environment' component is "
                "defined: 280 K is used"),
            std::string::npos)
      << warnings[0].formatted;
  Model m = Model::fromFlat(std::move(flat));
  const double decay = std::exp(-0.5);
  EXPECT_NEAR(valueAt(m, "p1.T", 1.0), 280 + 70 * decay, 1e-6);
  EXPECT_NEAR(valueAt(m, "p2.T", 1.0), 280 + 70 * decay, 1e-6);
  std::vector<std::string> n = names(m);
  EXPECT_TRUE(has(n, "environment.T"));
  EXPECT_FALSE(has(n, "p1.warm"));
  EXPECT_TRUE(has(n, "p1.cool"));
}

TEST(InnerOuter, InnerThatDoesNotFitTheOutersTypeIsAnError) {
  std::string msg = errorOf("Misfit");
  EXPECT_NE(msg.find("error: the outer element 'room.b1.ambient' does not fit its inner "
                     "'ambient' (IO.Other): it has no element 'T' of the outer's type IO.Ambient"),
            std::string::npos)
      << msg;
}

TEST(InnerOuter, AnOuterCannotBeModified) {
  try {
    FlatModel::fromString(
        "model A\n  parameter Real T = 1;\nend A;\nmodel U\n  outer A a(T = 2);\nend U;\n"
        "model Top\n  inner A a;\n  U u;\nend Top;\n",
        "Mod.mo");
    FAIL() << "a modified outer was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Mod.mo:5:11: error: the outer element 'u.a' cannot "
                                         "have a modification"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pneumo
