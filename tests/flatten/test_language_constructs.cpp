// Language constructs of Modelica 3.6 that libraries still lean on: cardinality() (3.7.2.3),
// encapsulated classes (5.3.1), overconstrained connections with Connections.branch/root/
// potentialRoot/isRoot/rooted and equalityConstraint (9.4), inner/outer classes and arrays of
// inner/outer components (5.4), and their errors. Models are our own, run through the pneumo
// binary as a user runs them; every value is hand-computed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "engine/api/pipeline.h"
#include "engine/flatten/flat_model.h"
#include "engine/lang/diagnostics.h"

namespace pneumo {
namespace {

namespace fs = std::filesystem;

// Gain: y = 2 u, u = 1 when nothing is connected to it. Wrap: its own connect(u, g.u) is one
// occurrence of u, so u = 5 unless it is connected from outside as well. Source: y = 3, and
// fanout tells how many connect() name y.
const char* kCard = R"mo(package Card
  connector RealInput = input Real;
  connector RealOutput = output Real;
  block Gain
    RealInput u;
    RealOutput y;
  equation
    if cardinality(u) == 0 then
      u = 1;
    end if;
    y = 2*u;
  end Gain;
  block Source
    parameter Real k = 3;
    RealOutput y;
    Real fanout;
  equation
    y = k;
    if cardinality(y) == 0 then
      fanout = 0;
    elseif cardinality(y) == 1 then
      fanout = 1;
    elseif cardinality(y) == 2 then
      fanout = 2;
    elseif cardinality(y) == 3 then
      fanout = 3;
    else
      fanout = 4;
    end if;
  end Source;
  block Wrap
    RealInput u;
    RealOutput y;
    Gain g;
  equation
    if cardinality(u) == 1 then
      u = 5;
    end if;
    connect(u, g.u);
    connect(g.y, y);
  end Wrap;
  model Top
    parameter Boolean withExtra = false;
    Source src;
    Gain free;
    Gain fed[2];
    Gain extra if withExtra;
    Wrap w1;
    Wrap w2;
  equation
    for i in 1:2 loop
      connect(src.y, fed[i].u);
    end for;
    connect(src.y, w2.u);
    connect(src.y, extra.u);
  end Top;
  model TopExtra = Top(withExtra = true);
  model Checked "an assert on the topology"
    Pin p;
    Real x = time;
  equation
    p.v = 1;
    assert(cardinality(p) > 0, "Checked.p must be connected");
  end Checked;
  connector Pin
    Real v;
    flow Real i;
  end Pin;
  model InBinding
    Pin p;
    parameter Integer n = cardinality(p);
  end InBinding;
  model NotAConnector
    Real x = 1;
  equation
    if cardinality(x) == 0 then
    end if;
  end NotAConnector;
  model AroundConnect
    Gain a, b;
  equation
    if cardinality(a.y) == 0 then
      connect(a.y, b.u);
    end if;
  end AroundConnect;
end Card;
)mo";

// Encapsulated classes: lookup stops at them, so Open imports what it uses; B sees A through
// the encapsulated package that holds both.
const char* kSealed = R"mo(package Sealed
  constant Real g = 9.81;
  model Mass
    parameter Real m = 2;
  end Mass;
  encapsulated model Open
    import Sealed.Mass;
    import Sealed.g;
    Mass body(m = 3);
    Real w = body.m*g;
    Real v(start = 1, fixed = true, stateSelect = StateSelect.prefer);
  equation
    der(v) = -v;
  end Open;
  encapsulated model Closed
    Mass body;
  end Closed;
  encapsulated model ClosedConstant
    Real w = g;
  end ClosedConstant;
  model Plain
    Mass body(m = 4);
    Real w = body.m*g;
  end Plain;
  encapsulated package Inner
    model A
      Real y = 1;
    end A;
    model B
      A a;
      Real z = 2*a.y;
    end B;
  end Inner;
end Sealed;
)mo";

// Overconstrained connections: a planar orientation as {cos, sin} of its angle (two variables,
// one degree of freedom) with its equalityConstraint, the sine of the angle between two. Loop
// closes a loop of connections: fixed - drive - load and fixed - spring - load.
const char* kPlanar = R"mo(package Planar
  record Orientation
    Real c;
    Real s;
    function equalityConstraint
      input Orientation R1;
      input Orientation R2;
      output Real residue[1];
    algorithm
      residue := {R1.s*R2.c - R1.c*R2.s};
    end equalityConstraint;
  end Orientation;
  connector Frame
    Orientation R;
    flow Real tau;
  end Frame;
  model Fixed
    Frame frame_b;
  equation
    Connections.root(frame_b.R);
    frame_b.R.c = 1;
    frame_b.R.s = 0;
  end Fixed;
  partial model Joint "frame_b is frame_a turned by q"
    Frame frame_a, frame_b;
    Real q;
    Real aNearer "1 when frame_a is nearer the root";
  equation
    Connections.branch(frame_a.R, frame_b.R);
    frame_b.R.c = frame_a.R.c*cos(q) - frame_a.R.s*sin(q);
    frame_b.R.s = frame_a.R.s*cos(q) + frame_a.R.c*sin(q);
    frame_a.tau + frame_b.tau = 0;
    aNearer = if Connections.rooted(frame_a.R) then 1 else 0;
  end Joint;
  model Driven
    extends Joint;
    parameter Real w = 0.5;
  equation
    q = w*time;
  end Driven;
  model Spring
    extends Joint;
    parameter Real k = 2;
  equation
    frame_b.tau = k*q;
  end Spring;
  model Load
    Frame frame_a;
    parameter Real tau = 3;
  equation
    frame_a.tau = tau;
  end Load;
  model Loop
    Fixed fixed;
    Driven drive;
    Spring spring;
    Load load;
  equation
    connect(fixed.frame_b, drive.frame_a);
    connect(fixed.frame_b, spring.frame_a);
    connect(drive.frame_b, load.frame_a);
    connect(spring.frame_b, load.frame_a);
  end Loop;
  model Anchor "fixes its frame when it is the root of its tree"
    parameter Integer priority = 1;
    Frame frame_a;
    Real isRoot;
  equation
    Connections.potentialRoot(frame_a.R, priority);
    if Connections.isRoot(frame_a.R) then
      frame_a.R.c = 1;
      frame_a.R.s = 0;
      isRoot = 1;
    else
      frame_a.tau = 0;
      isRoot = 0;
    end if;
  end Anchor;
  model Chain
    Anchor a1(priority = 1);
    Driven drive;
    Anchor a2(priority = 2);
  equation
    connect(a1.frame_a, drive.frame_a);
    connect(drive.frame_b, a2.frame_a);
  end Chain;
  model ChainReversed = Chain(a1(priority = 3));
  model NoRoot
    Driven d1, d2;
  equation
    connect(d1.frame_b, d2.frame_a);
  end NoRoot;
  model NotOverdetermined
    Real x = time;
  equation
    Connections.root(x);
  end NotOverdetermined;
  model Unique
    Fixed fixed;
  equation
    Connections.uniqueRoot(fixed.frame_b.R, "one");
  end Unique;
end Planar;
)mo";

// Inner and outer classes and arrays of inner/outer components: a heater's law is the inner
// class of the nearest enclosing model; a sensor reads the two ambients of its site.
const char* kRooms = R"mo(package Rooms
  model Base
    Real y = 1;
  end Base;
  model Strong
    Real y = 3;
  end Strong;
  model Heater
    outer model Law = Base;
    Law law;
    Real q = law.y;
  end Heater;
  model House
    inner model Law = Strong;
    Heater h1, h2;
  end House;
  model Street
    inner model Law = Base;
    House house;
    Heater h;
  end Street;
  model Orphan
    Heater h;
  end Orphan;
  model WrongKind
    inner package Law = Rooms;
    Heater h;
  end WrongKind;
  model Ambient
    parameter Real T = 293;
  end Ambient;
  model Sensor
    outer Ambient amb[2];
    Real dT = amb[2].T - amb[1].T;
  end Sensor;
  model Site
    inner Ambient amb[2](T = {280, 300});
    Sensor s;
  end Site;
  model SiteMismatch
    inner Ambient amb[3];
    Sensor s;
  end SiteMismatch;
  model ModifiedOuter
    inner Ambient amb[2];
    Sensor s(amb(T = {1, 2}));
  end ModifiedOuter;
end Rooms;
)mo";

// enumeration(:): a replaceable enumeration type whose literals the user's redeclaration gives.
const char* kOpenEnum = R"mo(package OpenEnum
  type Colors = enumeration(red, green, blue);
  model Lamp
    replaceable type E = enumeration(:);
    parameter E c;
    Real x = if c == E.red then 1 else 2;
  end Lamp;
  model Use
    Lamp l(redeclare type E = Colors, c = Colors.green);
  end Use;
  model Bare
    Lamp l;
  end Bare;
end OpenEnum;
)mo";

class LanguageConstructs : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("pneumo_language_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
    write("Card.mo", kCard);
    write("Sealed.mo", kSealed);
    write("Planar.mo", kPlanar);
    write("Rooms.mo", kRooms);
    write("OpenEnum.mo", kOpenEnum);
  }
  void TearDown() override { fs::remove_all(root_); }

  void write(const std::string& relative, const std::string& text) {
    std::ofstream(root_ / relative) << text;
  }

  // `pneumo simulate FILE --model MODEL --stop STOP`: its exit code and its output.
  int run(const std::string& file, const std::string& model, double stop, std::string* out) {
    std::string csv = (root_ / (model + ".csv")).string();
    std::string cmd = "cd '" + root_.string() + "' && '" PNEUMO_EXE "' simulate " + file +
                      " -L . --model " + model + " --stop " + std::to_string(stop) + " -o '" + csv +
                      "' 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out->append(buf, n);
    int status = pclose(pipe);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  // The last row of a simulation that must succeed, by column name.
  std::map<std::string, double> finalRow(const std::string& file, const std::string& model,
                                         double stop) {
    std::string out;
    EXPECT_EQ(run(file, model, stop, &out), 0) << out;
    std::ifstream in(root_ / (model + ".csv"));
    std::string header, line, last;
    std::getline(in, header);
    while (std::getline(in, line)) {
      if (!line.empty()) last = line;
    }
    std::map<std::string, double> row;
    std::stringstream names(header), values(last);
    std::string name, value;
    while (std::getline(names, name, ',') && std::getline(values, value, ','))
      row[name] = std::stod(value);
    return row;
  }

  // The message of the ModelError flattening MODEL of FILE throws ("" when none).
  std::string errorOf(const std::string& file, const std::string& model) {
    try {
      LoadOptions options;
      options.libraryPaths = {root_.string()};
      options.modelName = model;
      flattenFile(sources_, (root_ / file).string(), options);
    } catch (const lang::ModelError& e) {
      return e.format();
    }
    return "";
  }

  fs::path root_;
  lang::SourceManager sources_;
};

TEST_F(LanguageConstructs, CardinalityCountsTheConnectsOfEachConnector) {
  auto top = finalRow("Card.mo", "Card.Top", 1);
  // free.u has no connect: u = 1, y = 2. fed[1], fed[2] and w2 take src.y = 3: y = 6.
  EXPECT_DOUBLE_EQ(top.at("free.y"), 2.0);
  EXPECT_DOUBLE_EQ(top.at("fed[1].y"), 6.0);
  EXPECT_DOUBLE_EQ(top.at("fed[2].y"), 6.0);
  // w1.u occurs once (Wrap's own connect): u = 5, y = 10; w2.u twice: the source's 3.
  EXPECT_DOUBLE_EQ(top.at("w1.y"), 10.0);
  EXPECT_DOUBLE_EQ(top.at("w2.y"), 6.0);
  // src.y: two connects in the for-equation and one to w2; the one to the removed 'extra'
  // vanishes with it.
  EXPECT_DOUBLE_EQ(top.at("src.fanout"), 3.0);
  auto extra = finalRow("Card.mo", "Card.TopExtra", 1);
  EXPECT_DOUBLE_EQ(extra.at("src.fanout"), 4.0);
  EXPECT_DOUBLE_EQ(extra.at("extra.y"), 6.0);
}

TEST_F(LanguageConstructs, CardinalityInAnAssertChecksTheTopology) {
  std::string out;
  EXPECT_NE(run("Card.mo", "Card.Checked", 1, &out), 0);
  EXPECT_NE(out.find("Checked.p must be connected"), std::string::npos) << out;
}

TEST_F(LanguageConstructs, CardinalityOutsideConditionsAndAssertsIsRefused) {
  std::string binding = errorOf("Card.mo", "Card.InBinding");
  EXPECT_NE(binding.find("Card.mo:"), std::string::npos) << binding;
  EXPECT_NE(binding.find("cardinality(p) is only allowed in the condition of an if-clause and in "
                         "assert()"),
            std::string::npos)
      << binding;
  std::string notConnector = errorOf("Card.mo", "Card.NotAConnector");
  EXPECT_NE(notConnector.find("'x' is not a connector"), std::string::npos) << notConnector;
  std::string around = errorOf("Card.mo", "Card.AroundConnect");
  EXPECT_NE(around.find("cardinality(a.y) in the condition of an if-equation that contains "
                        "connect()"),
            std::string::npos)
      << around;
}

TEST_F(LanguageConstructs, EncapsulatedClassesSeeOnlyTheirElementsAndImports) {
  // Open imports Mass and g: w = 3 * 9.81. Plain sees them through Sealed: w = 4 * 9.81.
  // The predefined StateSelect is visible inside it: v = exp(-t).
  auto open = finalRow("Sealed.mo", "Sealed.Open", 1);
  EXPECT_NEAR(open.at("w"), 3 * 9.81, 1e-12);
  EXPECT_NEAR(open.at("v"), std::exp(-1.0), 1e-5);
  EXPECT_NEAR(finalRow("Sealed.mo", "Sealed.Plain", 1).at("w"), 4 * 9.81, 1e-12);
  // B, inside the encapsulated package Inner, sees its sibling A: z = 2.
  EXPECT_DOUBLE_EQ(finalRow("Sealed.mo", "Sealed.Inner.B", 1).at("z"), 2.0);
  std::string closed = errorOf("Sealed.mo", "Sealed.Closed");
  EXPECT_NE(closed.find("Sealed.mo:16:5: error: unknown class 'Mass': 'Mass' is not visible "
                        "inside the encapsulated model 'Sealed.Closed'"),
            std::string::npos)
      << closed;
  EXPECT_NE(closed.find("import Sealed.Mass;"), std::string::npos) << closed;
  std::string constant = errorOf("Sealed.mo", "Sealed.ClosedConstant");
  EXPECT_NE(constant.find("'g'"), std::string::npos) << constant;
  EXPECT_EQ(constant.find("9.81"), std::string::npos) << constant;
}

TEST_F(LanguageConstructs, ALoopOfOverdeterminedConnectionsIsBrokenByEqualityConstraint) {
  // 20 unknowns; the four connects give 21 equations, one too many, unless the loop's last
  // connection (spring.frame_b, load.frame_a) equates sin(angle difference) instead of c and s.
  auto loop = finalRow("Planar.mo", "Planar.Loop", 1);
  const double w = 0.5, k = 2, tau = 3, t = 1;
  EXPECT_NEAR(loop.at("drive.q"), w * t, 1e-9);
  EXPECT_NEAR(loop.at("spring.q"), w * t, 1e-6);  // the loop closes: same angle both ways
  EXPECT_NEAR(loop.at("load.frame_a.R.c"), std::cos(w * t), 1e-6);
  EXPECT_NEAR(loop.at("load.frame_a.R.s"), std::sin(w * t), 1e-6);
  EXPECT_NEAR(loop.at("spring.frame_b.R.c"), std::cos(w * t), 1e-6);
  // Torques: the spring carries k q, the drive the rest of the load; the ground takes -tau.
  EXPECT_NEAR(loop.at("spring.frame_b.tau"), k * w * t, 1e-6);
  EXPECT_NEAR(loop.at("drive.frame_b.tau"), -(tau + k * w * t), 1e-6);
  EXPECT_NEAR(loop.at("fixed.frame_b.tau"), -tau, 1e-6);
  // Both joints hang from the root by their frame_a.
  EXPECT_DOUBLE_EQ(loop.at("drive.aNearer"), 1.0);
  EXPECT_DOUBLE_EQ(loop.at("spring.aNearer"), 1.0);
}

TEST_F(LanguageConstructs, PotentialRootsOfTheLowestPriorityBecomeRoots) {
  // a1 (priority 1) is the root: its frame is fixed, a2's frame is turned by the drive.
  auto chain = finalRow("Planar.mo", "Planar.Chain", 1);
  EXPECT_DOUBLE_EQ(chain.at("a1.isRoot"), 1.0);
  EXPECT_DOUBLE_EQ(chain.at("a2.isRoot"), 0.0);
  EXPECT_NEAR(chain.at("a2.frame_a.R.c"), std::cos(0.5), 1e-9);
  EXPECT_NEAR(chain.at("a2.frame_a.R.s"), std::sin(0.5), 1e-9);
  EXPECT_DOUBLE_EQ(chain.at("drive.aNearer"), 1.0);
  // a1's priority 3 > 2: a2 is the root, and a1's frame is turned back by the drive.
  auto reversed = finalRow("Planar.mo", "Planar.ChainReversed", 1);
  EXPECT_DOUBLE_EQ(reversed.at("a1.isRoot"), 0.0);
  EXPECT_DOUBLE_EQ(reversed.at("a2.isRoot"), 1.0);
  EXPECT_NEAR(reversed.at("a1.frame_a.R.c"), std::cos(0.5), 1e-6);
  EXPECT_NEAR(reversed.at("a1.frame_a.R.s"), -std::sin(0.5), 1e-6);
  EXPECT_DOUBLE_EQ(reversed.at("drive.aNearer"), 0.0);
}

TEST_F(LanguageConstructs, ConnectionGraphErrorsNameTheRecord) {
  std::string noRoot = errorOf("Planar.mo", "Planar.NoRoot");
  EXPECT_NE(noRoot.find("none is a root"), std::string::npos) << noRoot;
  EXPECT_NE(noRoot.find("d1.frame_"), std::string::npos) << noRoot;
  std::string notOver = errorOf("Planar.mo", "Planar.NotOverdetermined");
  EXPECT_NE(notOver.find("Planar.mo:"), std::string::npos) << notOver;
  EXPECT_NE(notOver.find("Connections.root(): 'x' is not an overdetermined record"),
            std::string::npos)
      << notOver;
  std::string unique = errorOf("Planar.mo", "Planar.Unique");
  EXPECT_NE(unique.find("Connections.uniqueRoot() is not supported"), std::string::npos) << unique;
}

TEST_F(LanguageConstructs, OuterClassesAreTheInnerClassOfTheNearestEnclosingModel) {
  // The house's inner Law (Strong, y = 3) is nearer its heaters than the street's (Base, 1).
  auto street = finalRow("Rooms.mo", "Rooms.Street", 1);
  EXPECT_DOUBLE_EQ(street.at("house.h1.q"), 3.0);
  EXPECT_DOUBLE_EQ(street.at("house.h2.q"), 3.0);
  EXPECT_DOUBLE_EQ(street.at("h.q"), 1.0);
  std::string orphan = errorOf("Rooms.mo", "Rooms.Orphan");
  EXPECT_NE(orphan.find("Rooms.mo:9:17: error: 'h' declares 'outer model Law', but no enclosing "
                        "model declares an 'inner' class 'Law'"),
            std::string::npos)
      << orphan;
  std::string kind = errorOf("Rooms.mo", "Rooms.WrongKind");
  EXPECT_NE(kind.find("the outer class 'Law' of 'h' is a model, its inner in 'Rooms.WrongKind' a "
                      "package"),
            std::string::npos)
      << kind;
}

TEST_F(LanguageConstructs, ArraysOfInnerAndOuterComponents) {
  // s.amb is the site's amb: dT = 300 - 280.
  EXPECT_DOUBLE_EQ(finalRow("Rooms.mo", "Rooms.Site", 1).at("s.dT"), 20.0);
  std::string sizes = errorOf("Rooms.mo", "Rooms.SiteMismatch");
  EXPECT_NE(sizes.find("the outer element 's.amb' is an array of size {2}, its inner 'amb' is an "
                       "array of size {3}"),
            std::string::npos)
      << sizes;
  std::string modified = errorOf("Rooms.mo", "Rooms.ModifiedOuter");
  EXPECT_NE(modified.find("'s.amb' is an outer element and cannot be modified"), std::string::npos)
      << modified;
}

TEST_F(LanguageConstructs, AnOpenEnumerationTakesTheLiteralsOfItsRedeclaration) {
  // c = Colors.green is not E.red (Colors.red): x = 2.
  EXPECT_DOUBLE_EQ(finalRow("OpenEnum.mo", "OpenEnum.Use", 1).at("l.x"), 2.0);
  std::string bare = errorOf("OpenEnum.mo", "OpenEnum.Bare");
  EXPECT_NE(bare.find("type 'OpenEnum.Lamp.E' is 'enumeration(:)', whose literals are left open, "
                      "and 'l.c' uses it: redeclare it with an enumeration type, e.g. 'redeclare "
                      "type E = MyEnumeration'"),
            std::string::npos)
      << bare;
}

}  // namespace
}  // namespace pneumo
