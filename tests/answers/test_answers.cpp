// Stored answers: every bundled model run through the real `pneumo` binary, as a user runs it,
// and a few of its columns at a few times (and, for optimizations, the objective) compared with
// the values in tests/answers/NAME.answer to the digits that file states.
//
// A regression net, not a reference: the answers hold what pneumo computed when
// tests/answers/regenerate wrote them (the closed-form checks live in tests/golden). Each answer
// with a `mutation` is also run with that parameter 1 % off, which must fail the comparison, so
// an answer that would pass whatever the model does is itself a failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/bad/run_pneumo.h"

namespace {

namespace fs = std::filesystem;
using pneumo_bad::runPneumo;
using pneumo_bad::ScratchDir;
using pneumo_bad::slurp;

const fs::path kAnswers = fs::path(PNEUMO_SOURCE_DIR) / "tests" / "answers";

// One stored value: at a time of a column, or a scalar the command prints (`name = value`),
// or a tracking error computed from the rows.
struct Expected {
  enum class Kind { Row, Scalar, Metric } kind = Kind::Row;
  double time = 0;
  std::string name;
  double value = 0;
  int line = 0;
};

// An answer file: what to run and what it must give.
struct Answer {
  std::string model, command, mutation;
  std::vector<std::pair<std::string, std::string>>
      files;                         // name, text written to the scratch folder
  std::vector<std::string> prepare;  // pneumo commands run first
  int digits = 0;
  std::map<std::string, double> floors;
  // errors DESIRED MEASURED AFTER: seed eq. 34 over the rows at or after AFTER.
  std::string errorDesired, errorMeasured;
  double errorAfter = 0;
  std::vector<Expected> expected;
};

std::string withSource(std::string s) {
  const std::string key = "{src}";
  for (std::size_t at; (at = s.find(key)) != std::string::npos;)
    s.replace(at, key.size(), PNEUMO_SOURCE_DIR);
  return s;
}

Answer readAnswer(const fs::path& path) {
  Answer a;
  std::ifstream in(path);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    std::string rest;
    std::getline(words >> std::ws, rest);
    auto bad = [&](const std::string& why) {
      ADD_FAILURE() << path.string() << ":" << number << ": " << why << ": " << line;
    };
    if (key == "model")
      a.model = rest;
    else if (key == "command")
      a.command = withSource(rest);
    else if (key == "mutation")
      a.mutation = rest;
    else if (key == "run")
      a.prepare.push_back(withSource(rest));
    else if (key == "digits")
      a.digits = std::stoi(rest);
    else if (key == "file") {
      std::size_t space = rest.find(' ');
      a.files.emplace_back(rest.substr(0, space), rest.substr(space + 1) + "\n");
    } else if (key == "floor") {
      std::istringstream f(rest);
      std::string name;
      double value = 0;
      if (!(f >> name >> value)) bad("floor needs COLUMN VALUE");
      a.floors[name] = value;
    } else if (key == "errors") {
      std::istringstream f(rest);
      if (!(f >> a.errorDesired >> a.errorMeasured >> a.errorAfter))
        bad("errors needs DESIRED MEASURED AFTER");
    } else if (key == "scalar" || key == "metric") {
      Expected e;
      e.kind = key == "scalar" ? Expected::Kind::Scalar : Expected::Kind::Metric;
      e.line = number;
      std::istringstream f(rest);
      if (!(f >> e.name >> e.value)) bad(key + " needs NAME VALUE");
      a.expected.push_back(e);
    } else {
      Expected e;
      e.line = number;
      std::istringstream f(line);
      if (!(f >> e.time >> e.name >> e.value)) bad("a row is TIME COLUMN VALUE");
      a.expected.push_back(e);
    }
  }
  return a;
}

// A CSV result: its header and its rows.
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  }
};

Table readCsv(const fs::path& path) {
  Table t;
  std::istringstream in(slurp(path));
  std::string line;
  if (std::getline(in, line)) {
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) t.names.push_back(cell);
  }
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> row;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    t.rows.push_back(row);
  }
  return t;
}

// `name = value` lines of the command's standard output.
std::map<std::string, double> printedScalars(const std::string& out) {
  std::map<std::string, double> scalars;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::size_t eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    std::string name = line.substr(0, eq);
    name.erase(0, name.find_first_not_of(' '));
    try {
      scalars[name] = std::stod(line.substr(eq + 3));
    } catch (const std::exception&) {
    }
  }
  return scalars;
}

// What the stored value is compared with, and the mismatches found.
struct Comparison {
  std::vector<std::string> mismatches;
};

Comparison compare(const Answer& a, const Table& t, const std::map<std::string, double>& scalars) {
  Comparison c;
  const double unit = std::pow(10.0, 1 - a.digits);
  const double span = t.rows.empty() ? 0 : std::abs(t.rows.back()[0] - t.rows.front()[0]);
  for (const Expected& e : a.expected) {
    double actual = NAN;
    std::string where = e.name;
    if (e.kind == Expected::Kind::Row) {
      int col = t.column(e.name);
      where += " at t = " + std::to_string(e.time);
      if (col < 0) {
        c.mismatches.push_back("line " + std::to_string(e.line) + ": no column '" + e.name + "'");
        continue;
      }
      // The first row at the stored time (a rounding-level change of a free final time may move
      // it; at an event the rows before and after it share the time, and regenerate stores the
      // first).
      for (const std::vector<double>& row : t.rows) {
        if (std::abs(row[0] - e.time) > 1e-6 * std::max(span, 1.0)) continue;
        actual = row[col];
        break;
      }
    } else if (e.kind == Expected::Kind::Scalar) {
      auto it = scalars.find(e.name);
      if (it != scalars.end()) actual = it->second;
    } else {
      int desired = t.column(a.errorDesired), measured = t.column(a.errorMeasured);
      double worst = 0, sum = 0;
      int n = 0;
      for (const std::vector<double>& row : t.rows) {
        if (desired < 0 || measured < 0 || row[0] < a.errorAfter) continue;
        double err = std::abs(row[desired] - row[measured]);
        worst = std::max(worst, err);
        sum += err;
        ++n;
      }
      if (n > 0) actual = e.name == "MaxError" ? worst : e.name == "MeanError" ? sum / n : NAN;
    }
    auto floor = a.floors.find(e.name);
    double tolerance =
        unit * std::max(std::abs(e.value), floor == a.floors.end() ? 0.0 : floor->second);
    if (!(std::abs(actual - e.value) <= tolerance)) {
      std::ostringstream m;
      m.precision(10);
      m << "line " << e.line << ": " << where << " is " << actual << ", the answer " << e.value
        << " +- " << tolerance;
      c.mismatches.push_back(m.str());
    }
  }
  return c;
}

// Runs the answer's command (with extra options) in dir; fails the test if it does not succeed.
bool runAnswer(const Answer& a, const fs::path& dir, const std::string& extra,
               const std::string& out, Table& table, std::map<std::string, double>& scalars) {
  pneumo_bad::RunResult r = runPneumo(dir, a.command + " " + extra + " -o " + out);
  EXPECT_EQ(r.exitCode, 0) << a.command << " " << extra << "\n" << r.err;
  if (r.exitCode != 0) return false;
  table = readCsv(dir / out);
  scalars = printedScalars(r.out);
  return true;
}

class StoredAnswer : public ::testing::TestWithParam<std::string> {};

TEST_P(StoredAnswer, Matches) {
  const fs::path path = kAnswers / (GetParam() + ".answer");
  Answer a = readAnswer(path);
  ASSERT_FALSE(a.command.empty()) << path << " has no command";
  ASSERT_GE(a.digits, 2) << path << " states no digits";
  ASSERT_FALSE(a.expected.empty()) << path << " stores no values";
  ScratchDir dir("answer_" + GetParam());
  for (const auto& [name, text] : a.files) std::ofstream(dir.path() / name) << text;
  for (const std::string& prepare : a.prepare) {
    pneumo_bad::RunResult r = runPneumo(dir.path(), prepare);
    ASSERT_EQ(r.exitCode, 0) << prepare << "\n" << r.err;
  }
  Table table;
  std::map<std::string, double> scalars;
  ASSERT_TRUE(runAnswer(a, dir.path(), "", "result.csv", table, scalars));
  Comparison c = compare(a, table, scalars);
  for (const std::string& m : c.mismatches) ADD_FAILURE() << path.string() << ": " << m;
  // The answer must tell a change of behaviour from a rounding-level one.
  if (!a.mutation.empty()) {
    ASSERT_TRUE(runAnswer(a, dir.path(), "--set " + a.mutation, "mutated.csv", table, scalars));
    EXPECT_FALSE(compare(a, table, scalars).mismatches.empty())
        << path.string() << ": the run with --set " << a.mutation << " passes the answer too";
  }
}

std::vector<std::string> answerNames() {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(kAnswers)) {
    if (e.path().extension() == ".answer") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Models, StoredAnswer, ::testing::ValuesIn(answerNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

// Every simulatable model and optimization class of examples/ and models/ has its answer.
TEST(StoredAnswers, CoverEveryBundledModel) {
  std::set<std::string> covered;
  for (const std::string& name : answerNames()) {
    std::ifstream in(kAnswers / (name + ".answer"));
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("model ", 0) == 0) covered.insert(line.substr(6));
    }
  }
  for (const char* top : {"examples", "models"}) {
    for (const fs::directory_entry& e :
         fs::recursive_directory_iterator(fs::path(PNEUMO_SOURCE_DIR) / top)) {
      if (e.path().extension() != ".mo") continue;
      std::string text = slurp(e.path());
      // Packages of parts and partial models are not run on their own.
      bool runnable = text.find("\nmodel ") != std::string::npos || text.rfind("model ", 0) == 0 ||
                      text.find("\noptimization ") != std::string::npos;
      if (!runnable) continue;
      std::string relative = fs::relative(e.path(), PNEUMO_SOURCE_DIR).string();
      EXPECT_TRUE(covered.count(relative)) << relative << " has no stored answer";
    }
  }
}

}  // namespace
