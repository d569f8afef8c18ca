// `pneumo regress` as a user runs it, on a library written here (RegLib: package folders, a
// class file and a class inside a package.mo) whose examples have closed-form answers, with
// reference folders in the Modelica Association's layout computed from those answers.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/command_test.h"

namespace {

namespace fs = std::filesystem;

const char* kPackage = R"mo(package RegLib "examples with closed-form answers"
end RegLib;
)mo";

// Sawtooth is declared in the package file, the others in files of their own.
const char* kExamples = R"mo(within RegLib;
package Examples
  model Sawtooth "x = t - 0.5 floor(2 t): reset to 0 whenever it reaches 0.5; n counts"
    Real x(start = 0, fixed = true);
    Integer n(start = 0, fixed = true);
  equation
    der(x) = 1;
    when x >= 0.5 then
      reinit(x, 0);
      n = pre(n) + 1;
    end when;
    annotation(experiment(StopTime = 1.2, Interval = 0.01));
  end Sawtooth;
end Examples;
)mo";

const char* kDecay = R"mo(within RegLib.Examples;
model Decay "x = exp(-t), r = -exp(-t)"
  Real x(start = 1, fixed = true);
  Real r = -x;
equation
  der(x) = r;
  annotation(experiment(StopTime = 2, Interval = 0.01, Tolerance = 1e-8));
end Decay;
)mo";

const char* kOscillator = R"mo(within RegLib.Examples;
model Oscillator "x = sin t"
  Real x(start = 0, fixed = true);
  Real v(start = 1, fixed = true);
equation
  der(x) = v;
  der(v) = -x;
  annotation(experiment(StopTime = 6, Interval = 0.02, Tolerance = 1e-8));
end Oscillator;
)mo";

const char* kBroken = R"mo(within RegLib.Examples;
model Broken
  Real x(start = 1, fixed = true);
equation
  der(x) = -y;
end Broken;
)mo";

// Takes tens of seconds: 1e5 s of an oscillation (for the time limit).
const char* kSlow = R"mo(within RegLib.Examples;
model Slow
  Real x(start = 0, fixed = true);
  Real v(start = 1, fixed = true);
equation
  der(x) = v;
  der(v) = -x;
  annotation(experiment(StopTime = 100000, Tolerance = 1e-10));
end Slow;
)mo";

using Signal = std::function<double(double)>;

class RegressCommand : public pneumo::testing::CommandTest {
 protected:
  void SetUp() override {
    CommandTest::SetUp();
    fs::create_directories(dir_ / "lib/RegLib/Examples");
    write("lib/RegLib/package.mo", kPackage);
    write("lib/RegLib/Examples/package.mo", kExamples);
    write("lib/RegLib/Examples/Decay.mo", kDecay);
    write("lib/RegLib/Examples/Oscillator.mo", kOscillator);
    write("lib/RegLib/Examples/Broken.mo", kBroken);
    write("lib/RegLib/Examples/Slow.mo", kSlow);
  }

  // REF/RegLib/Examples/NAME/{NAME.csv, comparisonSignals.txt}: rows of time and the signals.
  void reference(const std::string& ref, const std::string& name,
                 const std::vector<std::string>& signals,
                 const std::vector<std::vector<double>>& rows) {
    const std::string folder = ref + "/RegLib/Examples/" + name;
    fs::create_directories(dir_ / folder);
    std::ostringstream csv, list;
    csv.precision(17);
    csv << "\"time\"";
    list << "time\n";
    for (const std::string& signal : signals) {
      csv << ",\"" << signal << "\"";
      list << signal << "\n";
    }
    csv << "\n";
    for (const std::vector<double>& row : rows) {
      for (std::size_t c = 0; c < row.size(); ++c) csv << (c ? "," : "") << row[c];
      csv << "\n";
    }
    write(folder + "/" + name + ".csv", csv.str());
    write(folder + "/comparisonSignals.txt", list.str());
  }

  // Rows at stop * k / n, k = 0..n, of the signals' formulas.
  static std::vector<std::vector<double>> sampled(double stop, int n,
                                                  const std::vector<Signal>& signals) {
    std::vector<std::vector<double>> rows;
    for (int k = 0; k <= n; ++k) {
      const double t = stop * k / n;
      rows.push_back({t});
      for (const Signal& f : signals) rows.back().push_back(f(t));
    }
    return rows;
  }

  // The four examples: Decay and Sawtooth as computed, Oscillator 1 % too large, Broken.
  void references(const std::string& ref) {
    reference(
        ref, "Decay", {"x", "r"},
        sampled(2, 200,
                {[](double t) { return std::exp(-t); }, [](double t) { return -std::exp(-t); }}));
    reference(ref, "Oscillator", {"x"},
              sampled(6, 300, {[](double t) { return 1.01 * std::sin(t); }}));
    reference(ref, "Broken", {"x"}, sampled(1, 10, {[](double t) { return std::exp(-t); }}));
    // Every 10 ms; at the resets (0.5 and 1) two rows: the left limit (x = 0.5, n - 1), then
    // the right (x = 0, n).
    std::vector<std::vector<double>> rows;
    for (int k = 0; k <= 120; ++k) {
      const double t = k / 100.0;
      const double n = std::floor(k / 50.0);
      if (k == 50 || k == 100) rows.push_back({t, 0.5, n - 1});
      rows.push_back({t, t - 0.5 * n, n});
    }
    reference(ref, "Sawtooth", {"x", "n"}, rows);
  }

  // The line of stdout that names cls (after the verdict word), or "".
  std::string lineOf(const std::string& cls) const {
    std::istringstream in(out_);
    for (std::string line; std::getline(in, line);) {
      std::istringstream words(line);
      std::string verdict, name;
      words >> verdict >> name;
      if (name == cls) return line;
    }
    return "";
  }
  static bool startsWith(const std::string& s, const std::string& prefix) {
    return s.rfind(prefix, 0) == 0;
  }
};

TEST_F(RegressCommand, EachOutcomeHasItsLineAndASummary) {
  references("ref");
  ASSERT_EQ(run("regress lib --reference ref"), 1) << out_ << err_;
  EXPECT_TRUE(startsWith(lineOf("RegLib.Examples.Decay"), "match")) << out_;
  EXPECT_TRUE(startsWith(lineOf("RegLib.Examples.Sawtooth"), "match")) << out_;
  // The oscillator's reference is 1 % too large: off by 0.01 at the peaks, where the
  // tolerance is 0.2 % of 2.02.
  const std::string differs = lineOf("RegLib.Examples.Oscillator");
  EXPECT_TRUE(startsWith(differs, "differs")) << out_;
  EXPECT_NE(differs.find("x at t = "), std::string::npos) << differs;
  EXPECT_NE(differs.find("vs reference"), std::string::npos) << differs;
  EXPECT_NE(differs.find("tolerance 0.00403986, 54.8 % of the points"), std::string::npos)
      << differs;
  // Broken fails with the first error, where it is.
  const std::string fails = lineOf("RegLib.Examples.Broken");
  EXPECT_TRUE(startsWith(fails, "fails")) << out_;
  EXPECT_NE(fails.find("Broken.mo:5:"), std::string::npos) << fails;
  EXPECT_NE(fails.find("error:"), std::string::npos) << fails;
  EXPECT_NE(out_.find("4 examples: 2 match, 1 differ, 1 fail;"), std::string::npos) << out_;
  // One line per example and the summary, in the order of the class names.
  EXPECT_EQ(std::count(out_.begin(), out_.end(), '\n'), 5) << out_;
  EXPECT_LT(out_.find("RegLib.Examples.Broken"), out_.find("RegLib.Examples.Decay"));
}

TEST_F(RegressCommand, OnlyRunsTheSelectedExamples) {
  references("ref");
  ASSERT_EQ(run("regress lib --reference ref --only RegLib.Examples.Decay"), 0) << out_ << err_;
  EXPECT_TRUE(startsWith(lineOf("RegLib.Examples.Decay"), "match")) << out_;
  EXPECT_NE(out_.find("1 examples: 1 match, 0 differ, 0 fail;"), std::string::npos) << out_;
  // A glob, and a list: the differing one alone gives exit 1.
  ASSERT_EQ(run("regress lib --reference ref --only '*.Saw*,RegLib.Examples.Oscillator'"), 1);
  EXPECT_NE(out_.find("2 examples: 1 match, 1 differ, 0 fail;"), std::string::npos) << out_;
  // A package name selects the classes inside it.
  ASSERT_EQ(run("regress lib --reference ref --only RegLib.Examples"), 1);
  EXPECT_NE(out_.find("4 examples:"), std::string::npos) << out_;
  ASSERT_EQ(run("regress lib --reference ref --only Other"), 1);
  EXPECT_NE(err_.find("no example to run"), std::string::npos) << err_;
}

TEST_F(RegressCommand, ParallelRunsGiveTheSameLines) {
  references("ref");
  ASSERT_EQ(run("regress lib --reference ref"), 1);
  std::vector<std::string> serial;
  for (const char* c : {"Broken", "Decay", "Oscillator", "Sawtooth"})
    serial.push_back(lineOf(std::string("RegLib.Examples.") + c).substr(0, 8));
  ASSERT_EQ(run("regress lib --reference ref -j 2"), 1) << out_ << err_;
  for (std::size_t k = 0; k < serial.size(); ++k) {
    const char* c = std::vector<const char*>{"Broken", "Decay", "Oscillator", "Sawtooth"}[k];
    EXPECT_EQ(lineOf(std::string("RegLib.Examples.") + c).substr(0, 8), serial[k]) << out_;
  }
  EXPECT_NE(out_.find("4 examples: 2 match, 1 differ, 1 fail;"), std::string::npos) << out_;
  EXPECT_NE(out_.find("(-j 2)"), std::string::npos) << out_;
}

TEST_F(RegressCommand, AnExamplePastTheTimeLimitFailsAndTheOthersRun) {
  references("ref");
  reference("ref", "Slow", {"x"}, sampled(100000, 10000, {[](double t) { return std::sin(t); }}));
  ASSERT_EQ(run("regress lib --reference ref --only '*.Slow,*.Decay' -j 2 --timeout 1"), 1)
      << out_ << err_;
  const std::string slow = lineOf("RegLib.Examples.Slow");
  EXPECT_TRUE(startsWith(slow, "fails")) << out_;
  EXPECT_NE(slow.find("time limit of 1 s"), std::string::npos) << slow;
  EXPECT_TRUE(startsWith(lineOf("RegLib.Examples.Decay"), "match")) << out_;
}

TEST_F(RegressCommand, UpdateWritesResultsThatThenMatch) {
  // New examples: a reference folder with comparisonSignals.txt only (the span comes from the
  // experiment annotation), and the oscillator's wrong reference, replaced.
  references("ref");
  fs::create_directories(dir_ / "mine/RegLib/Examples/Decay");
  write("mine/RegLib/Examples/Decay/comparisonSignals.txt", "time\nx\n");
  fs::copy(dir_ / "ref/RegLib/Examples/Oscillator", dir_ / "mine/RegLib/Examples/Oscillator");
  fs::copy(dir_ / "ref/RegLib/Examples/Sawtooth", dir_ / "mine/RegLib/Examples/Sawtooth");
  ASSERT_EQ(run("regress lib --reference mine"), 1);
  ASSERT_EQ(run("regress lib --reference mine --update -j 2"), 0) << out_ << err_;
  EXPECT_TRUE(startsWith(lineOf("RegLib.Examples.Decay"), "updated")) << out_;
  EXPECT_NE(out_.find("3 examples: 3 updated, 0 fail;"), std::string::npos) << out_;
  // No temporary file is left beside them.
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir_ / "mine"))
    EXPECT_EQ(e.path().string().find(".part"), std::string::npos) << e.path();

  // Decay's new reference: x = exp(-t) over the experiment's 0..2 s, every 0.01 s.
  std::istringstream csv(slurp(dir_ / "mine/RegLib/Examples/Decay/Decay.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "\"time\",\"x\"");
  int rows = 0;
  double last = -1;
  while (std::getline(csv, line)) {
    const double t = std::stod(line.substr(0, line.find(',')));
    const double x = std::stod(line.substr(line.find(',') + 1));
    EXPECT_NEAR(x, std::exp(-t), 1e-6) << line;
    last = t;
    ++rows;
  }
  EXPECT_EQ(rows, 201);
  EXPECT_DOUBLE_EQ(last, 2.0);
  EXPECT_EQ(slurp(dir_ / "mine/RegLib/Examples/Decay/comparisonSignals.txt"), "time\nx\n");
  // The oscillator's reference is now sin t: within 1e-5 of it at t = 6.
  const std::string osc = slurp(dir_ / "mine/RegLib/Examples/Oscillator/Oscillator.csv");
  const std::string lastRow = osc.substr(osc.rfind('\n', osc.size() - 2) + 1);
  EXPECT_NEAR(std::stod(lastRow.substr(lastRow.find(',') + 1)), std::sin(6.0), 1e-5) << lastRow;

  ASSERT_EQ(run("regress lib --reference mine"), 0) << out_ << err_;
  EXPECT_NE(out_.find("3 examples: 3 match, 0 differ, 0 fail;"), std::string::npos) << out_;
}

TEST_F(RegressCommand, UpdateLeavesAFailingExamplesReferenceAlone) {
  references("ref");
  const std::string before = slurp(dir_ / "ref/RegLib/Examples/Broken/Broken.csv");
  ASSERT_EQ(run("regress lib --reference ref --update --only RegLib.Examples.Broken"), 1);
  EXPECT_TRUE(startsWith(lineOf("RegLib.Examples.Broken"), "fails")) << out_;
  EXPECT_EQ(slurp(dir_ / "ref/RegLib/Examples/Broken/Broken.csv"), before);
}

TEST_F(RegressCommand, BadReferencesAndUsageAreReported) {
  references("ref");
  // A signal the model does not have; a comparisonSignals.txt without "time".
  write("ref/RegLib/Examples/Decay/comparisonSignals.txt", "time\nx\nnope\n");
  write("ref/RegLib/Examples/Oscillator/comparisonSignals.txt", "x\n");
  ASSERT_EQ(
      run("regress lib --reference ref --only RegLib.Examples.Decay,RegLib.Examples.Oscillator"),
      1);
  EXPECT_NE(lineOf("RegLib.Examples.Decay").find("'nope' is not a column"), std::string::npos)
      << out_;
  EXPECT_NE(lineOf("RegLib.Examples.Oscillator").find("comparisonSignals.txt:1:1: error:"),
            std::string::npos)
      << out_;
  EXPECT_EQ(run("regress lib"), 2);
  EXPECT_NE(err_.find("--reference"), std::string::npos) << err_;
  EXPECT_EQ(run("regress lib --reference ref -j 0"), 2);
  EXPECT_EQ(run("regress lib --reference nowhere"), 1);
  EXPECT_NE(err_.find("not a folder"), std::string::npos) << err_;
}

}  // namespace
