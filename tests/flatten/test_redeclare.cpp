// Replaceable elements and redeclarations (Modelica 3.6, 7.3): a replaceable model redeclared in
// an extends clause and in a component modifier, a replaceable package used as a medium
// (constants and functions looked up through the redeclared package), component redeclarations
// as the MSL's voltage sources write them, redeclare model extends, each and final, constrainedby
// checked, redeclaring what is not replaceable, and short classes with modifiers. Every value is
// checked against its closed form.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/flatten/flat_model.h"
#include "engine/lang/diagnostics.h"

namespace pneumo {
namespace {

namespace fs = std::filesystem;

// package Laws: der(x) = -law(x) with a replaceable law, x(0) = 1. Linear (y = k u):
// x = exp(-k t). Quadratic (y = k u^2): x = 1/(1 + k t).
const char* kLaws = R"mo(package Laws
  partial model PartialLaw
    input Real u;
    output Real y;
  end PartialLaw;
  model Linear
    extends PartialLaw;
    parameter Real k = 1;
  equation
    y = k*u;
  end Linear;
  model Quadratic
    extends PartialLaw;
    parameter Real k = 1;
  equation
    y = k*u^2;
  end Quadratic;
  model Decay
    replaceable model Law = Linear constrainedby PartialLaw;
    Law law;
    Real x(start = 1, fixed = true);
  equation
    law.u = x;
    der(x) = -law.y;
  end Decay;
  model QuadDecay
    extends Decay(redeclare model Law = Quadratic(k = 2));
  end QuadDecay;
  model Both
    parameter Real kq = 3;
    Decay lin;
    Decay quad(redeclare model Law = Quadratic(k = kq));
  end Both;
  model Doubled "class extension: the law keeps its equations and gains y2 = 2 y"
    extends Decay;
    redeclare model extends Law
      output Real y2;
    equation
      y2 = 2*y;
    end Law;
  end Doubled;
  model Local "a redeclaration in the class body"
    extends Decay;
    redeclare model Law = Quadratic(k = 4);
  end Local;
  function lin
    input Real u;
    output Real y;
  algorithm
    y := u;
  end lin;
  function sq
    input Real u;
    output Real y;
  algorithm
    y := u*u;
  end sq;
  model FnDecay "a replaceable function: der(x) = -f(x)"
    replaceable function f = lin;
    Real x(start = 1, fixed = true);
  equation
    der(x) = -f(x);
  end FnDecay;
  model SqDecay
    extends FnDecay(redeclare function f = sq);
  end SqDecay;
  model Tripled = Decay(redeclare model Law = Linear(k = 3)) "a short class with modifiers";
  model UsesTripled
    Tripled t;
    Tripled u(law(k = 5));
  end UsesTripled;
end Laws;
)mo";

// package Gas: a medium's constants and functions, reached through a replaceable package.
const char* kGas = R"mo(package Gas
  partial package PartialMedium
    constant Real R;
    constant Real cp;
    constant Real cv = cp - R;
    function density
      input Real p;
      input Real T;
      output Real d;
    algorithm
      d := p/(R*T);
    end density;
    model BaseProperties
      parameter Real p = 2e5;
      parameter Real T = 400;
      Real d = p/(R*T);
    end BaseProperties;
  end PartialMedium;
  package Air
    extends PartialMedium(R = 287, cp = 1005);
  end Air;
  package Nitrogen
    extends PartialMedium(R = 296.8, cp = 1039);
  end Nitrogen;
  package Helium "a medium that extends its BaseProperties"
    extends PartialMedium(R = 2077, cp = 5193);
    redeclare model extends BaseProperties
      Real d2 = 2*d;
    end BaseProperties;
  end Helium;
  model Volume
    replaceable package Medium = PartialMedium;
    parameter Real p = 1e5;
    parameter Real T = 300;
    Real d = Medium.density(p, T);
    Real kappa = Medium.cp/Medium.cv;
    Medium.BaseProperties state;
  end Volume;
  model Rig
    replaceable package Medium = Air constrainedby PartialMedium;
    Volume v(redeclare package Medium = Medium);
    Volume n(redeclare package Medium = Nitrogen);
    Volume h(redeclare package Medium = Helium);
  end Rig;
  model N2Rig
    extends Rig(redeclare package Medium = Nitrogen);
  end N2Rig;
end Gas;
)mo";

// package Src: a replaceable block component, as the MSL's voltage sources hold their signal.
const char* kSrc = R"mo(package Src
  partial block Source
    parameter Real offset = 0;
    output Real y;
  end Source;
  block Const
    extends Source;
    parameter Real c = 1;
  equation
    y = offset + c;
  end Const;
  block Ramp
    extends Source;
    parameter Real rate = 1;
  equation
    y = offset + rate*time;
  end Ramp;
  block Bad
    parameter Real offset = 0;
    output Integer y;
  equation
    y = 1;
  end Bad;
  model Holder
    parameter Real off = 10;
    replaceable Const src constrainedby Source(final offset = off);
    Real x(start = 0, fixed = true);
  equation
    der(x) = src.y;
  end Holder;
  model RampHolder
    extends Holder(redeclare Ramp src(rate = 2));
  end RampHolder;
  model Top
    RampHolder a(off = 1);
    Holder b[2](redeclare each Ramp src(rate = 3));
    Holder c(redeclare Const src(c = 5));
    Holder d;
  end Top;
  model FinalRamp
    extends Holder(redeclare final Ramp src(rate = 2));
  end FinalRamp;
  model InBody
    extends Holder;
    redeclare Ramp src(rate = 4);
  end InBody;
end Src;
)mo";

class Redeclare : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("pneumo_redeclare_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
    write("Laws.mo", kLaws);
    write("Gas.mo", kGas);
    write("Src.mo", kSrc);
  }
  void TearDown() override { fs::remove_all(root_); }

  std::string write(const std::string& relative, const std::string& text) {
    fs::path p = root_ / relative;
    std::ofstream(p) << text;
    return p.string();
  }

  // The last row of `pneumo simulate FILE --model MODEL --stop STOP`, by column name.
  std::map<std::string, double> finalRow(const std::string& file, const std::string& model,
                                         double stop) {
    std::string csv = (root_ / (model + ".csv")).string();
    std::string cmd = "cd '" + root_.string() + "' && '" PNEUMO_EXE "' simulate " + file +
                      " -L . --model " + model + " --stop " + std::to_string(stop) + " -o '" + csv +
                      "' 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    std::string out;
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
    int status = pclose(pipe);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
    std::ifstream in(csv);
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

TEST_F(Redeclare, ReplaceableModelInExtendsAndInAComponentModifier) {
  // extends Decay(redeclare model Law = Quadratic(k = 2)): x(1) = 1/(1 + 2).
  auto q = finalRow("Laws.mo", "Laws.QuadDecay", 1);
  EXPECT_NEAR(q.at("x"), 1.0 / 3.0, 1e-5);
  EXPECT_NEAR(q.at("law.y"), 2.0 / 9.0, 1e-5);
  // Decay lin: the default law, x(1) = exp(-1); quad(redeclare ... Quadratic(k = kq)), kq = 3
  // from the enclosing model: x(1) = 1/4.
  auto b = finalRow("Laws.mo", "Laws.Both", 1);
  EXPECT_NEAR(b.at("lin.x"), std::exp(-1.0), 1e-5);
  EXPECT_NEAR(b.at("quad.x"), 0.25, 1e-5);
  EXPECT_NEAR(b.at("quad.law.y"), 3.0 * 0.25 * 0.25, 1e-5);
  // redeclare model Law = Quadratic(k = 4) in the body of a class extending Decay: 1/5.
  auto l = finalRow("Laws.mo", "Laws.Local", 1);
  EXPECT_NEAR(l.at("x"), 0.2, 1e-5);
}

TEST_F(Redeclare, ReplaceablePackageAsAMedium) {
  // d = p/(R T) through the medium's inherited function, kappa = cp/(cp - R) through its
  // constants; R and cp are the extends modifiers of Air and Nitrogen.
  const double dAir = 1e5 / (287.0 * 300.0), kAir = 1005.0 / (1005.0 - 287.0);
  const double dN2 = 1e5 / (296.8 * 300.0), kN2 = 1039.0 / (1039.0 - 296.8);
  auto rig = finalRow("Gas.mo", "Gas.Rig", 1);
  EXPECT_NEAR(rig.at("v.d"), dAir, 1e-12);  // redeclare package Medium = Medium (Air)
  EXPECT_NEAR(rig.at("v.kappa"), kAir, 1e-12);
  EXPECT_NEAR(rig.at("n.d"), dN2, 1e-12);
  EXPECT_NEAR(rig.at("n.kappa"), kN2, 1e-12);
  // Medium.BaseProperties, a model of the medium, uses the medium's R.
  EXPECT_NEAR(rig.at("v.state.d"), 2e5 / (287.0 * 400.0), 1e-12);
  EXPECT_NEAR(rig.at("n.state.d"), 2e5 / (296.8 * 400.0), 1e-12);
  // Helium's redeclare model extends BaseProperties: the inherited d and the added d2 = 2 d.
  EXPECT_NEAR(rig.at("h.state.d"), 2e5 / (2077.0 * 400.0), 1e-12);
  EXPECT_NEAR(rig.at("h.state.d2"), 4e5 / (2077.0 * 400.0), 1e-12);
  // extends Rig(redeclare package Medium = Nitrogen) reaches v through Medium = Medium.
  auto n2 = finalRow("Gas.mo", "Gas.N2Rig", 1);
  EXPECT_NEAR(n2.at("v.d"), dN2, 1e-12);
  EXPECT_NEAR(n2.at("v.kappa"), kN2, 1e-12);
}

TEST_F(Redeclare, ComponentRedeclarationsKeepTheConstraintsModifiers) {
  // der(x) = src.y, x(0) = 0; the constraint's final offset = off reaches every source.
  auto top = finalRow("Src.mo", "Src.Top", 1);
  // a: Ramp(rate = 2), offset = off = 1: y = 1 + 2 t, x(1) = 1 + 1 = 2.
  EXPECT_NEAR(top.at("a.src.y"), 3.0, 1e-9);
  EXPECT_NEAR(top.at("a.x"), 2.0, 1e-6);
  // b[i]: redeclare each Ramp(rate = 3), offset 10: y = 10 + 3 t, x(1) = 11.5.
  EXPECT_NEAR(top.at("b[1].x"), 11.5, 1e-6);
  EXPECT_NEAR(top.at("b[2].src.y"), 13.0, 1e-9);
  // c: Const(c = 5): y = 15. d: the default Const(c = 1): y = 11.
  EXPECT_NEAR(top.at("c.src.y"), 15.0, 1e-9);
  EXPECT_NEAR(top.at("d.src.y"), 11.0, 1e-9);
  // redeclare Ramp src(rate = 4) in the body of a class extending Holder: x(1) = 10 + 2.
  auto body = finalRow("Src.mo", "Src.InBody", 1);
  EXPECT_NEAR(body.at("x"), 12.0, 1e-6);
}

TEST_F(Redeclare, RedeclareModelExtendsAddsToTheReplacedClass) {
  // The law stays Linear (x = exp(-t)) and gains y2 = 2 y.
  auto d = finalRow("Laws.mo", "Laws.Doubled", 1);
  EXPECT_NEAR(d.at("x"), std::exp(-1.0), 1e-5);
  EXPECT_NEAR(d.at("law.y2"), 2.0 * std::exp(-1.0), 1e-5);
}

TEST_F(Redeclare, ReplaceableFunction) {
  // extends FnDecay(redeclare function f = sq): der(x) = -x^2, x(1) = 1/2; the default
  // f = lin gives exp(-1).
  EXPECT_NEAR(finalRow("Laws.mo", "Laws.SqDecay", 1).at("x"), 0.5, 1e-5);
  EXPECT_NEAR(finalRow("Laws.mo", "Laws.FnDecay", 1).at("x"), std::exp(-1.0), 1e-5);
}

TEST_F(Redeclare, ShortClassWithModifiers) {
  // model Tripled = Decay(redeclare model Law = Linear(k = 3)): x = exp(-3 t); with law(k = 5)
  // from outside, exp(-5 t); as the model itself, exp(-3 t).
  auto u = finalRow("Laws.mo", "Laws.UsesTripled", 0.5);
  EXPECT_NEAR(u.at("t.x"), std::exp(-1.5), 1e-5);
  EXPECT_NEAR(u.at("u.x"), std::exp(-2.5), 1e-5);
  auto t = finalRow("Laws.mo", "Laws.Tripled", 0.5);
  EXPECT_NEAR(t.at("x"), std::exp(-1.5), 1e-5);
}

// The MSL binds machine records to other records (frictionParameters = data.frictionParameters)
// whose final fields are computed from the others: the binding leaves them to their declaration.
TEST_F(Redeclare, RecordBindingLeavesFinalFieldsToTheirDeclaration) {
  write("Rec.mo", R"mo(model Rec
  record R
    parameter Real a = 1;
    final parameter Real b = 2*a;
  end R;
  parameter R r1(a = 3);
  parameter R r2 = r1;
  Real y = r2.b;
end Rec;
)mo");
  EXPECT_NEAR(finalRow("Rec.mo", "Rec", 1).at("y"), 6.0, 1e-12);
}

// A record bound to the constructor of another record with the same fields (a muscle's data
// set, data = DMSP10_200N()) takes that record's defaults for the fields the call leaves out,
// including defaults that refer to the other fields, and the call's arguments for the others.
TEST_F(Redeclare, RecordBindingToAnotherRecordsConstructorTakesItsDefaults) {
  write("Data.mo", R"mo(model Data
  record Small
    parameter Real r = 1;
    parameter Real L = 2;
    parameter Real area = r*L;
  end Small;
  record Large
    parameter Real r = 10;
    parameter Real L = 20;
    parameter Real area = 3*r*L;
  end Large;
  parameter Small a = Large();
  parameter Small b = Large(L = 5);
  parameter Small c = Small();
  Real ya = a.r + 0*time;
  Real yaL = a.L + 0*time;
  Real yArea = a.area + 0*time;
  Real yb = b.r + b.L + 0*time;
  Real ybArea = b.area + 0*time;
  Real yc = c.area + 0*time;
end Data;
)mo");
  auto row = finalRow("Data.mo", "Data", 1);
  EXPECT_NEAR(row.at("ya"), 10.0, 1e-12);
  EXPECT_NEAR(row.at("yaL"), 20.0, 1e-12);
  EXPECT_NEAR(row.at("yArea"), 600.0, 1e-12);
  EXPECT_NEAR(row.at("yb"), 15.0, 1e-12);
  EXPECT_NEAR(row.at("ybArea"), 150.0, 1e-12);
  EXPECT_NEAR(row.at("yc"), 2.0, 1e-12);
}

TEST_F(Redeclare, FinalRedeclarationCannotBeRedeclaredAgain) {
  write("M.mo", "model M\n  Src.FinalRamp h(redeclare Src.Const src);\nend M;\n");
  EXPECT_NE(errorOf("M.mo", "M")
                .find("M.mo:2:19: error: cannot redeclare an element that was redeclared 'final'"),
            std::string::npos)
      << errorOf("M.mo", "M");
  // A final modifier of the constraint cannot be overridden either.
  write("F.mo", "model F\n  Src.Holder h(src(offset = 3));\nend F;\n");
  EXPECT_NE(errorOf("F.mo", "F").find("cannot modify a 'final' element"), std::string::npos)
      << errorOf("F.mo", "F");
}

TEST_F(Redeclare, ConstrainedbyViolationsNameBothClassesAndTheElement) {
  struct Case {
    const char* model;
    const char* expected;
  };
  const Case cases[] = {
      // A missing element.
      {"model M\n  Laws.Decay d(redeclare model Law = Src.Const);\nend M;\n",
       "M.mo:2:16: error: the redeclared class 'Src.Const' does not fit the constraint "
       "'Laws.PartialLaw' of 'd.Law': it has no element 'u'"},
      // An element of another type.
      {"model M\n  Src.Holder h(redeclare Src.Bad src);\nend M;\n",
       "M.mo:2:16: error: the redeclared class 'Src.Bad' does not fit the constraint "
       "'Src.Source' of 'h.src': element 'y' is Integer there and Real in the constraint"},
      // A connector that does not fit: i is flow in the constraint's pin.
      {"model M\n  connector PinA\n    Real v;\n    flow Real i;\n  end PinA;\n"
       "  connector PinB\n    Real v;\n    Real i;\n  end PinB;\n"
       "  model A\n    PinA p;\n  end A;\n  model B\n    PinB p;\n  end B;\n"
       "  model H\n    replaceable A a;\n  end H;\n  H h(redeclare B a);\nend M;\n",
       "M.mo:19:7: error: the redeclared class 'M.B' does not fit the constraint 'M.A' of 'h.a': "
       "element 'p.i' is without input/output/flow/stream there and flow in the constraint "
       "(in 'M.PinB')"},
  };
  for (const Case& c : cases) {
    write("M.mo", c.model);
    std::string error = errorOf("M.mo", "M");
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.model << error;
  }
}

TEST_F(Redeclare, RedeclaringWhatIsNotReplaceableIsAnError) {
  struct Case {
    const char* model;
    const char* expected;
  };
  const Case cases[] = {
      {"model M\n  Src.Holder h(redeclare Src.Ramp x);\nend M;\n",
       "M.mo:2:16: error: 'h.x' is not replaceable and cannot be redeclared; declare it "
       "'replaceable Real x'"},
      {"model M\n  model Inner\n    Src.Const src;\n  end Inner;\n"
       "  Inner i(redeclare Src.Ramp src);\nend M;\n",
       "M.mo:5:11: error: 'i.src' is not replaceable and cannot be redeclared"},
      {"model M\n  model Inner\n    model Law = Laws.Linear;\n    Law law;\n  end Inner;\n"
       "  Inner i(redeclare model Law = Laws.Quadratic);\nend M;\n",
       "M.mo:6:11: error: 'Law' of 'i' is not replaceable and cannot be redeclared"},
      {"model M\n  Laws.Decay d(redeclare model Rule = Laws.Quadratic);\nend M;\n",
       "M.mo:2:16: error: 'redeclare model Rule': 'd' (Laws.Decay) has no class 'Rule' to "
       "redeclare"},
  };
  for (const Case& c : cases) {
    write("M.mo", c.model);
    std::string error = errorOf("M.mo", "M");
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.model << error;
  }
}

}  // namespace
}  // namespace pneumo
