// No lost or false data: a run stopped by SIGINT or SIGTERM, or by a solver failure part way,
// keeps every row computed until then in OUT.csv.part, whose last line says where and why it
// stopped; OUT.csv (the name of a complete result) never appears. Rows are checked against
// closed forms, so a kept row is a right row.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "run_pneumo.h"

namespace {

namespace fs = std::filesystem;
using pneumo_bad::runPneumo;
using pneumo_bad::ScratchDir;
using pneumo_bad::slurp;

// x'' = -x from x = 0, x' = 1: x = sin t, v = cos t.
const char* kOscillator = R"mo(model Oscillator
  Real x(start = 0, fixed = true);
  Real v(start = 1, fixed = true);
equation
  der(x) = v;
  der(v) = -x;
end Oscillator;
)mo";

// der(x) = sqrt(7 - t) turns NaN after t = 7: x = 2/3 (7^1.5 - (7 - t)^1.5) until then.
const char* kFailsAtSeven = R"mo(model FailsAtSeven
  Real x(start = 0, fixed = true);
equation
  der(x) = sqrt(7 - time);
end FailsAtSeven;
)mo";

struct Csv {
  std::string header;
  std::vector<std::vector<double>> rows;
  std::vector<std::string> comments;
  bool wellFormed = true;
};

// Rows of numbers after the header; '#' lines are collected apart.
Csv readCsv(const fs::path& p) {
  Csv csv;
  std::istringstream in(slurp(p));
  std::getline(in, csv.header);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#", 0) == 0) {
      csv.comments.push_back(line);
      continue;
    }
    // No data after the closing comment.
    if (!csv.comments.empty()) csv.wellFormed = false;
    std::vector<double> row;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) {
      char* end = nullptr;
      row.push_back(std::strtod(f.c_str(), &end));
      if (end == f.c_str() || *end != '\0' || !std::isfinite(row.back())) csv.wellFormed = false;
    }
    csv.rows.push_back(row);
  }
  return csv;
}

// Number of complete lines in a file.
long lines(const fs::path& p) {
  std::string text = slurp(p);
  return static_cast<long>(std::count(text.begin(), text.end(), '\n'));
}

// Starts pneumo in dir with stdout/stderr to files; returns its pid.
pid_t spawnPneumo(const fs::path& dir, const std::vector<std::string>& args) {
  pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(127);
    int out = ::open("stdout.txt", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int err = ::open("stderr.txt", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err, 2);
    std::vector<char*> argv;
    std::string exe = PNEUMO_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// Waits up to limit for the process; kills it and returns -1 if it does not end.
int waitExit(pid_t pid, std::chrono::seconds limit) {
  auto until = std::chrono::steady_clock::now() + limit;
  for (;;) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (std::chrono::steady_clock::now() > until) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// The file a run writes while it runs: out.csv.part.XXXXXX, renamed out.csv.part when it stops
// early ("" before it exists).
fs::path inFlight(const fs::path& dir) {
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().rfind("out.csv.part.", 0) == 0) return e.path();
  }
  return {};
}

// A long run, signalled once its first rows are on disk.
void interruptedRunKeepsItsRows(int signal, int expectedExit, const char* signalName) {
  ScratchDir dir(signalName);
  std::ofstream(dir.path() / "osc.mo") << kOscillator;
  pid_t pid = spawnPneumo(dir.path(), {"simulate", "osc.mo", "--stop", "100000", "--interval",
                                       "0.01", "--rtol", "1e-9", "-o", "out.csv"});
  ASSERT_GT(pid, 0);
  // Rows are flushed at least every 0.1 s: wait for a few hundred.
  auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (lines(inFlight(dir.path())) < 300 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(lines(inFlight(dir.path())), 300) << slurp(dir.path() / "stderr.txt");
  ASSERT_EQ(::kill(pid, signal), 0);
  int code = waitExit(pid, std::chrono::seconds(30));
  std::string err = slurp(dir.path() / "stderr.txt");
  EXPECT_EQ(code, expectedExit) << err;
  // Never under the name of a complete result.
  EXPECT_FALSE(fs::exists(dir.path() / "out.csv"));
  ASSERT_TRUE(fs::exists(dir.path() / "out.csv.part"));
  Csv csv = readCsv(dir.path() / "out.csv.part");
  EXPECT_EQ(csv.header, "time,x,v");
  EXPECT_TRUE(csv.wellFormed);
  ASSERT_GE(csv.rows.size(), 300u);
  // One closing line naming the last row's time and the signal.
  ASSERT_EQ(csv.comments.size(), 1u);
  double last = csv.rows.back()[0];
  char expected[128];
  std::snprintf(expected, sizeof expected,
                "# incomplete: the run stopped after the row at t = %g: interrupted by %s", last,
                signalName);
  EXPECT_EQ(csv.comments[0], expected);
  EXPECT_NE(err.find("the rows computed until then are in 'out.csv.part' (incomplete)"),
            std::string::npos)
      << err;
  // Every row in order, on the output grid, against x = sin t, v = cos t.
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    const std::vector<double>& row = csv.rows[k];
    ASSERT_EQ(row.size(), 3u) << "row " << k;
    EXPECT_NEAR(row[0], 0.01 * static_cast<double>(k), 1e-9);
    if (row[0] <= 50) {
      EXPECT_NEAR(row[1], std::sin(row[0]), 1e-5) << "t = " << row[0];
      EXPECT_NEAR(row[2], std::cos(row[0]), 1e-5) << "t = " << row[0];
    }
  }
}

TEST(Interrupt, SigintKeepsEveryRowAndSaysWhereItStopped) {
  interruptedRunKeepsItsRows(SIGINT, 130, "SIGINT");
}

TEST(Interrupt, SigtermKeepsEveryRowAndSaysWhereItStopped) {
  interruptedRunKeepsItsRows(SIGTERM, 143, "SIGTERM");
}

// A closed terminal (SIGHUP) ends a run as Ctrl-C does (it used to kill it without the line).
TEST(Interrupt, SighupKeepsEveryRowAndSaysWhereItStopped) {
  interruptedRunKeepsItsRows(SIGHUP, 129, "SIGHUP");
}

TEST(SolverFailure, AtSevenOfTenKeepsTheRowsUpToSeven) {
  ScratchDir dir("fail7");
  std::ofstream(dir.path() / "fail7.mo") << kFailsAtSeven;
  pneumo_bad::RunResult r =
      runPneumo(dir.path(), "simulate fail7.mo --stop 10 --interval 0.1 --rtol 1e-9 -o out.csv");
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "out.csv"));
  Csv csv = readCsv(dir.path() / "out.csv.part");
  EXPECT_TRUE(csv.wellFormed);
  ASSERT_EQ(csv.rows.size(), 71u);  // t = 0, 0.1, ..., 7
  EXPECT_NEAR(csv.rows.back()[0], 7.0, 1e-12);
  for (const std::vector<double>& row : csv.rows) {
    double t = row[0];
    EXPECT_NEAR(row[1], 2.0 / 3.0 * (std::pow(7.0, 1.5) - std::pow(7.0 - t, 1.5)), 1e-6)
        << "t = " << t;
  }
  // The last line says where the rows end and why: the time, the equation and its place.
  ASSERT_EQ(csv.comments.size(), 1u);
  const std::string& note = csv.comments[0];
  EXPECT_EQ(
      note.rfind("# incomplete: the run stopped after the row at t = 7: IDA failed at t = 7", 0),
      0u)
      << note;
  EXPECT_NE(note.find("equation 'der(x) = sqrt(7 - time)' at fail7.mo:4:3"), std::string::npos)
      << note;
  EXPECT_EQ(
      r.err.rfind(
          "pneumo: the run stopped at t = 7; the rows computed until then are in 'out.csv.part'",
          0),
      0u)
      << r.err;
  EXPECT_NE(r.err.find("a residual evaluated to NaN or Inf"), std::string::npos) << r.err;
}

TEST(SolverFailure, ANaNOutputIsNeverWrittenAsAResult) {
  ScratchDir dir("nanout");
  // y = sqrt(x) with x = 0.5 - t: NaN after t = 0.5, though no residual sees it.
  std::ofstream(dir.path() / "nanout.mo")
      << "model NanOut\n  Real x(start = 0.5, fixed = true);\n  Real y;\n"
         "equation\n  der(x) = -1;\n  y = sqrt(x);\nend NanOut;\n";
  pneumo_bad::RunResult r =
      runPneumo(dir.path(), "simulate nanout.mo --stop 1 --interval 0.01 -o out.csv");
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "out.csv"));
  Csv csv = readCsv(dir.path() / "out.csv.part");
  EXPECT_TRUE(csv.wellFormed) << "a row holds a value that is not a finite number";
  ASSERT_FALSE(csv.rows.empty());
  EXPECT_GE(csv.rows.back()[0], 0.49 - 1e-12);
  EXPECT_LE(csv.rows.back()[0], 0.5 + 1e-12);
  for (const std::vector<double>& row : csv.rows)
    EXPECT_NEAR(row[2], std::sqrt(0.5 - row[0]), 1e-6);
  ASSERT_EQ(csv.comments.size(), 1u);
  EXPECT_NE(csv.comments[0].find("nanout.mo:3:8: 'y' is NaN at t = "), std::string::npos)
      << csv.comments[0];
}

TEST(CompleteRun, IsRenamedAndHasNoClosingNote) {
  ScratchDir dir("complete");
  std::ofstream(dir.path() / "osc.mo") << kOscillator;
  pneumo_bad::RunResult r =
      runPneumo(dir.path(), "simulate osc.mo --stop 1 --interval 0.1 -o out.csv");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "out.csv.part"));
  Csv csv = readCsv(dir.path() / "out.csv");
  EXPECT_TRUE(csv.wellFormed);
  EXPECT_TRUE(csv.comments.empty());
  EXPECT_EQ(csv.rows.size(), 11u);
}

TEST(SolverFailure, OnStandardOutputTheLastLineSaysItIsIncomplete) {
  ScratchDir dir("stdout");
  std::ofstream(dir.path() / "fail7.mo") << kFailsAtSeven;
  pneumo_bad::RunResult r = runPneumo(dir.path(), "simulate fail7.mo --stop 10 --interval 1");
  EXPECT_EQ(r.exitCode, 1) << r.err;
  std::string out = r.out;
  ASSERT_FALSE(out.empty());
  out.pop_back();
  std::string lastLine = out.substr(out.find_last_of('\n') + 1);
  EXPECT_EQ(lastLine.rfind(
                "# incomplete: the run stopped after the row at t = 7: IDA failed at t = 7", 0),
            0u)
      << lastLine;
}

}  // namespace
