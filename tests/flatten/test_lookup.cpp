// Name lookup across files and packages: import clauses (qualified, unqualified, renaming,
// lists) and their place in the lookup order, 'within' for files outside their package's
// folder, constructs read but not supported (an error only when a model uses them, naming the
// construct and the instance), and `--model Full.Name` without a model file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/flatten/flat_model.h"
#include "engine/lang/diagnostics.h"

namespace pneumo {
namespace {

namespace fs = std::filesystem;

// A scratch library folder named after the test and the process.
class LibraryDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("pneumo_lookup_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  std::string write(const std::string& relative, const std::string& text) {
    fs::path p = root_ / relative;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }

  flat::Model flattenPath(const std::string& path, const std::string& model = "") {
    LoadOptions options;
    options.libraryPaths = {root_.string()};
    options.modelName = model;
    return flattenFile(sources_, path, options);
  }

  // The message of the ModelError flattening throws ("" when none).
  std::string errorOf(const std::string& path, const std::string& model = "") {
    try {
      flattenPath(path, model);
    } catch (const lang::ModelError& e) {
      return e.format();
    }
    return "";
  }

  // Runs the pneumo command in the scratch folder; returns stdout+stderr, sets *rc.
  std::string pneumo(const std::string& args, int* rc) {
    std::string cmd = "cd '" + root_.string() + "' && '" PNEUMO_EXE "' " + args + " 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    std::string out;
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
    int status = pclose(pipe);
    *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return out;
  }

  double binding(const flat::Model& m, const std::string& name) {
    int i = m.find(name);
    EXPECT_GE(i, 0) << name;
    if (i < 0 || !m.variables[i].binding) return NAN;
    double v = NAN;
    EXPECT_TRUE(m.graph.isConst(*m.variables[i].binding, &v)) << name;
    return v;
  }

  fs::path root_;
  lang::SourceManager sources_;
};

const char* kPackages = R"mo(package A
  constant Real k = 2;
  constant Real g = 9.81;
  model C
    parameter Real p = 1;
  end C;
  package Inner
    constant Real deep = 7;
    model D
      parameter Real q = 4;
    end D;
  end Inner;
end A;
)mo";

TEST_F(LibraryDir, ImportForms) {
  write("A.mo", kPackages);
  std::string model = write("M.mo", R"mo(model M
  import A.C;
  import AI = A.Inner;
  import A.Inner.*;
  import A.{k, g};
  import A.Inner.deep;
  C c(p = k);
  AI.D d1(q = g);
  D d2(q = deep);
end M;
)mo");
  flat::Model m = flattenPath(model);
  EXPECT_EQ(binding(m, "c.p"), 2.0);    // qualified import of a class, of a constant (list)
  EXPECT_EQ(binding(m, "d1.q"), 9.81);  // renaming import
  EXPECT_EQ(binding(m, "d2.q"), 7.0);   // unqualified import, qualified import of a constant
}

TEST_F(LibraryDir, ImportsInPackagesAndTheirLookupOrder) {
  write("A.mo", kPackages);
  write("B.mo", R"mo(package B
  model C
    parameter Real p = 20;
  end C;
  package Uses
    import A.C;
    model Here
      C c;
    end Here;
    package Local
      model C
        parameter Real p = 300;
      end C;
      import A.C;
      model There
        C c;
      end There;
    end Local;
  end Uses;
end B;
)mo");
  // Uses imports A.C, which hides B.C of the enclosing package.
  EXPECT_EQ(binding(flattenPath(write("M1.mo", "model M1\n  B.Uses.Here h;\nend M1;\n")), "h.c.p"),
            1.0);
  // A class declared in the scope comes before that scope's imports.
  EXPECT_EQ(
      binding(flattenPath(write("M2.mo", "model M2\n  B.Uses.Local.There t;\nend M2;\n")), "t.c.p"),
      300.0);
}

TEST_F(LibraryDir, ImportsAreNotInherited) {
  write("A.mo", kPackages);
  std::string model = write("M.mo", R"mo(package P
  model Base
    import A.C;
    C c;
  end Base;
  model Derived
    extends Base;
    C other;
  end Derived;
end P;
model M
  P.Derived d;
end M;
)mo");
  std::string error = errorOf(model, "M");
  EXPECT_NE(error.find("M.mo:8:5: error: unknown class 'C'"), std::string::npos) << error;
}

TEST_F(LibraryDir, ImportOfAMissingClassNamesTheImport) {
  write("A.mo", kPackages);
  std::string model = write("M.mo", "model M\n  import A.Nothing;\n  Nothing n;\nend M;\n");
  std::string error = errorOf(model);
  EXPECT_NE(error.find("M.mo:2:3: error: import 'A.Nothing': no such class"), std::string::npos)
      << error;
}

// The issue's example: Lib/Comps/Rot/Examples/Ex.mo uses Components.A, which
// Lib/Comps/Rot/Components/A.mo defines.
TEST_F(LibraryDir, WithinResolvesThroughTheEnclosingPackages) {
  write("Lib/package.mo", "package Lib\n  constant Real top = 3;\nend Lib;\n");
  write("Lib/Comps/package.mo", "within Lib;\npackage Comps\nend Comps;\n");
  write("Lib/Comps/Rot/package.mo", "within Lib.Comps;\npackage Rot\nend Rot;\n");
  write("Lib/Comps/Rot/Components/package.mo",
        "within Lib.Comps.Rot;\npackage Components\nend Components;\n");
  write("Lib/Comps/Rot/Components/A.mo",
        "within Lib.Comps.Rot.Components;\nmodel A\n  parameter Real a = 5;\nend A;\n");
  write("Lib/Comps/Rot/Examples/package.mo",
        "within Lib.Comps.Rot;\npackage Examples\nend Examples;\n");
  const char* ex = R"mo(within Lib.Comps.Rot.Examples;
model Ex
  Components.A inst(a = top);
end Ex;
)mo";
  std::string inLibrary = write("Lib/Comps/Rot/Examples/Ex.mo", ex);
  flat::Model m = flattenPath(inLibrary);
  EXPECT_EQ(m.name, "Lib.Comps.Rot.Examples.Ex");
  EXPECT_EQ(binding(m, "inst.a"), 3.0);
  // The same file in another folder still belongs to Lib.Comps.Rot.Examples.
  std::string elsewhere = write("work/Ex.mo", ex);
  EXPECT_EQ(binding(flattenPath(elsewhere), "inst.a"), 3.0);
  // --model accepts the simple name of the file's class and its full name.
  EXPECT_EQ(binding(flattenPath(elsewhere, "Ex"), "inst.a"), 3.0);
  EXPECT_EQ(binding(flattenPath(elsewhere, "Lib.Comps.Rot.Examples.Ex"), "inst.a"), 3.0);
}

TEST_F(LibraryDir, WithinAnUnknownPackageIsAnError) {
  std::string model = write("M.mo", "within Nowhere.Pkg;\nmodel M\nend M;\n");
  std::string error = errorOf(model);
  EXPECT_NE(error.find("M.mo:1:8: error: 'within Nowhere.Pkg': no such package"), std::string::npos)
      << error;
}

// A package full of constructs outside the subset: only what a model uses is an error.
const char* kMixed = R"mo(package Mixed
  expandable connector Bus
  end Bus;
  operator record Complex
    Real re;
    Real im;
  end Complex;
  function twice
    input Real u;
    output Real y;
  algorithm
    y := 2*u;
  end twice;
  model Plain
    parameter Real v = 1;
  end Plain;
  model WithAlgorithm
    Real x;
  algorithm
    x := 1;
  end WithAlgorithm;
  model WithInner
    inner Plain world;
  end WithInner;
  model Holder
    replaceable Plain part constrainedby Plain;
  end Holder;
end Mixed;
)mo";

TEST_F(LibraryDir, UnusedUnsupportedConstructsAreNoError) {
  write("Mixed.mo", kMixed);
  std::string model = write("M.mo",
                            "model M\n  Mixed.Plain p(v = 2);\n  Mixed.Holder h;\n"
                            "  Mixed.Holder g(redeclare Mixed.Plain part(v = 3));\nend M;\n");
  flat::Model m = flattenPath(model);
  EXPECT_EQ(binding(m, "p.v"), 2.0);
  EXPECT_EQ(binding(m, "h.part.v"), 1.0);  // a replaceable component keeps its default
  EXPECT_EQ(binding(m, "g.part.v"), 3.0);  // and is redeclared (tests/flatten/test_redeclare.cpp)
}

TEST_F(LibraryDir, UsedUnsupportedConstructsNameTheConstructAndTheInstance) {
  std::string lib = write("Mixed.mo", kMixed);
  struct Case {
    const char* use;
    const char* expected;
  };
  const Case cases[] = {
      {"  Mixed.Complex z;\n",
       "Mixed.mo:4:3: error: 'operator record' (operator overloading) is not supported yet (used "
       "in record 'Mixed.Complex', needed by 'z')"},
  };
  for (const Case& c : cases) {
    std::string model = write("M.mo", std::string("model M\n") + c.use + "end M;\n");
    std::string error = errorOf(model);
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.use << error;
  }
  (void)lib;
}

// --model Full.Name without a model file: the class comes from the -L folder, and its
// experiment annotation sets the time span. x = exp(-k t), k = 2: x(0.5) = exp(-1).
TEST_F(LibraryDir, ModelByFullNameWithoutAFile) {
  write("Lib/package.mo", "package Lib\n  constant Real k = 2;\nend Lib;\n");
  write("Lib/Examples/package.mo", "within Lib;\npackage Examples\nend Examples;\n");
  write("Lib/Examples/Decay.mo", R"mo(within Lib.Examples;
model Decay
  import Lib.k;
  Real x(start = 1, fixed = true);
equation
  der(x) = -k*x;
  annotation(experiment(StopTime = 0.5, Interval = 0.25));
end Decay;
)mo");
  int rc = -1;
  std::string out = pneumo("simulate --model Lib.Examples.Decay -L . -o decay.csv", &rc);
  ASSERT_EQ(rc, 0) << out;
  std::ifstream csv(root_ / "decay.csv");
  std::string header, line, last;
  std::getline(csv, header);
  int rows = 0;
  while (std::getline(csv, line)) {
    if (!line.empty() && line[0] != '#') {
      last = line;
      ++rows;
    }
  }
  EXPECT_EQ(header, "time,x");
  EXPECT_EQ(rows, 3);  // 0, 0.25, 0.5 from the experiment annotation
  double t = 0, x = 0;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf", &t, &x), 2) << last;
  EXPECT_DOUBLE_EQ(t, 0.5);
  EXPECT_NEAR(x, std::exp(-1.0), 1e-4);

  out = pneumo("check --model Lib.Examples.Nothing -L .", &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("--model Lib.Examples.Nothing: no such class in the library folders"),
            std::string::npos)
      << out;
  out = pneumo("check -L .", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("missing model file"), std::string::npos) << out;
}

}  // namespace
}  // namespace pneumo
