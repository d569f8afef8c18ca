// What the generated real-time binary, the SIL binary and the FMU do on each way out
// (tests/codegen/models/ExitPaths.mo): the RT binary leaves the simulated device in its safe
// state on every exit (end of --duration, terminate(), a failed assertion, a NaN output, the
// watchdog, SIGINT/SIGTERM) with the log cut at a whole row, and refuses malformed options;
// the SIL stops on a fault with exit 1, keeping OUT.csv.part with an "# incomplete" line; the
// FMU follows the FMI 2.0 state machine, refuses non-finite inputs, resets every variable, and
// takes communication steps that are not whole multiples of its fixed step.
#include <dlfcn.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "codegen/codegen.h"
#include "codegen/fmi2/fmi2Functions.h"
#include "engine/api/initial_point.h"
#include "tests/codegen/harness.h"

namespace pneumo {
namespace {

using namespace cgtest;

struct ExitModel {
  codegen::Result result;
  fs::path rt, sil;
  std::string fmu;
};

// ExitPaths generated with its FMU, its RT and SIL binaries built once for all the processes of
// this test binary (ctest runs each test in its own): in a folder named after the test
// binary's modification time, built under a file lock by the first test that needs it.
ExitModel& exitModel() {
  static ExitModel m = [] {
    ExitModel x;
    const fs::path root = kWork / "ExitPathsShared";
    fs::create_directories(root);
    const int lock = ::open((root / "lock").c_str(), O_CREAT | O_RDWR, 0644);
    EXPECT_GE(lock, 0);
    ::flock(lock, LOCK_EX);
    const fs::path dir =
        root / std::to_string(fs::last_write_time("/proc/self/exe").time_since_epoch().count());
    x.result.name = "exitpaths";
    x.result.directory = (dir / "exitpaths").string();
    const std::string base = x.result.directory + "/" + x.result.name;
    x.rt = base + "_rt";
    x.sil = base + "_sil";
    x.fmu = base + ".fmu";
    if (!fs::exists(dir / "ready")) {
      for (const auto& old : fs::directory_iterator(root)) {
        if (old.is_directory()) fs::remove_all(old.path());
      }
      const structure::CompiledModel model = compileExample("tests/codegen/models/ExitPaths.mo");
      codegen::Options options;
      options.fmu = true;
      options.name = x.result.name;
      x.result = codegen::generate(model, options, x.result.directory,
                                   pneumo::api::initialPointForCodegen(model));
      build(x.result, base + "_rt.cpp", x.result.name + "_rt", "-pthread");
      build(x.result, base + "_sil.cpp", x.result.name + "_sil");
      x.fmu = codegen::packageFmu(x.result);
      std::ofstream(dir / "ready") << "built\n";
    }
    ::flock(lock, LOCK_UN);
    ::close(lock);
    return x;
  }();
  return m;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The log ends on a whole row: a newline last, and every row has the header's field count.
void expectWholeRows(const fs::path& log, long minRows) {
  const std::string text = slurp(log);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  std::stringstream lines(text);
  std::string line;
  std::getline(lines, line);
  const long fields = std::count(line.begin(), line.end(), ',');
  long rows = 0;
  while (std::getline(lines, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << "row " << rows << ": " << line;
    ++rows;
  }
  EXPECT_GE(rows, minRows);
}

const char* const kSafeLast = "simulated device: last command the safe state, outputs 0";

int rt(const std::string& args, std::string* log) {
  return shell(q(exitModel().rt) + " --device sim --overruns 1000000 " + args, log);
}

TEST(RtExit, EndOfDurationLeavesTheSafeState) {
  std::string log;
  const fs::path csv = fs::path(exitModel().result.directory) / "end.csv";
  ASSERT_EQ(rt("--duration 0.05 -o " + q(csv), &log), 0) << log;
  EXPECT_NE(log.find("end of the duration"), std::string::npos) << log;
  EXPECT_NE(log.find(kSafeLast), std::string::npos) << log;
  expectWholeRows(csv, 50);
}

TEST(RtExit, FailedAssertionNamesItAndLeavesTheSafeState) {
  std::string log;
  const fs::path csv = fs::path(exitModel().result.directory) / "assert.csv";
  EXPECT_EQ(rt("--duration 1 --set tAssert=0.02 -o " + q(csv), &log), 3) << log;
  EXPECT_NE(log.find("safe state: assertion failed: ExitPaths: time past tAssert at t = 0.02"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find(kSafeLast), std::string::npos) << log;
  // The loop stopped in the period of the fault: 21 rows, the last with its fault code.
  const Table t = readCsv(csv);
  ASSERT_EQ(t.rows.size(), 21u);
  EXPECT_EQ(t.rows.back()[t.col("fault")], 8.0);
  EXPECT_EQ(t.rows[19][t.col("fault")], 0.0);
}

TEST(RtExit, TerminateEndsNormallyInTheSafeState) {
  std::string log;
  EXPECT_EQ(rt("--duration 1 --set tTerminate=0.03", &log), 0) << log;
  EXPECT_NE(log.find("the model called terminate() at t = 0.03"), std::string::npos) << log;
  EXPECT_NE(log.find(kSafeLast), std::string::npos) << log;
}

TEST(RtExit, NanOutputTripsWithoutALimit) {
  std::string log;
  EXPECT_EQ(rt("--duration 1 --set tNan=0.01", &log), 3) << log;
  EXPECT_NE(log.find("safe state: not finite (output y) at t = 0.01"), std::string::npos) << log;
  EXPECT_NE(log.find(kSafeLast), std::string::npos) << log;
}

TEST(RtExit, WatchdogIsOnByDefault) {
  std::string log;
  // The simulated DAQ delivers 10 frames, then none: the default watchdog (5 periods) trips.
  EXPECT_EQ(rt("--duration 1 --sim-stall 10", &log), 3) << log;
  EXPECT_NE(log.find("safe state: watchdog timeout at t = 0.015"), std::string::npos) << log;
  EXPECT_NE(log.find(kSafeLast), std::string::npos) << log;
  EXPECT_EQ(rt("--duration 1 --sim-stall 10 --watchdog 50", &log), 3) << log;
  EXPECT_NE(log.find("safe state: watchdog timeout at t = 0.06"), std::string::npos) << log;
  // Turned off explicitly, a stalled device runs to the end.
  EXPECT_EQ(rt("--duration 0.05 --sim-stall 10 --watchdog off", &log), 0) << log;
  EXPECT_NE(log.find(kSafeLast), std::string::npos) << log;
}

TEST(RtExit, SignalsStopTheLoopInTheSafeStateOnAWholeRow) {
  for (const auto& [signal, status] : {std::pair<const char*, int>{"TERM", 143}, {"INT", 130}}) {
    std::string log;
    const fs::path csv =
        fs::path(exitModel().result.directory) / (std::string("signal_") + signal + ".csv");
    // A long run, stopped after 0.3 s (the exit status of wait is the binary's own).
    const std::string command = q(exitModel().rt) +
                                " --device sim --overruns 1000000 --duration 100 -o " + q(csv) +
                                " 2>&1 & pid=$!; sleep 0.3; kill -" + signal + " $pid; wait $pid";
    EXPECT_EQ(shell(command, &log), status) << log;
    EXPECT_NE(log.find("stopped by signal"), std::string::npos) << log;
    EXPECT_NE(log.find(kSafeLast), std::string::npos) << log;
    expectWholeRows(csv, 10);
  }
}

TEST(RtExit, MalformedOptionsAreRefused) {
  for (const char* args :
       {"--duration 0",   "--duration abc", "--duration 0.0004",  "--duration -1",
        "--duration inf", "--duration nan", "--watchdog abc",     "--watchdog -5",
        "--watchdog 0",   "--watchdog 2.5", "--limit y=nan:nan",  "--limit y=abc:def",
        "--limit y=5:1",  "--limit y=1:",   "--limit nosuch=0:1", "--fifo abc",
        "--fifo 0",       "--overruns -1",  "--set tau=abc",      "--set nosuch=1",
        "--sim-stall x"}) {
    std::string log;
    EXPECT_EQ(rt(args, &log), 2) << args << "\n" << log;
    EXPECT_NE(log.find("error:"), std::string::npos) << args << "\n" << log;
  }
  std::string log;
  EXPECT_EQ(rt("--duration 0.0004", &log), 2);
  EXPECT_NE(log.find("shorter than one period"), std::string::npos) << log;
  // One-sided limits are written with inf.
  EXPECT_EQ(rt("--duration 0.01 --limit y=-inf:inf", &log), 0) << log;
}

// ---- The SIL ---------------------------------------------------------------------------------

TEST(SilExit, CompleteRunRenamesThePart) {
  const fs::path dir = fs::path(exitModel().result.directory), csv = dir / "sil_ok.csv";
  fs::remove(csv);
  std::string log;
  ASSERT_EQ(shell(q(exitModel().sil) + " --stop 0.1 -o " + q(csv), &log), 0) << log;
  EXPECT_TRUE(fs::exists(csv));
  EXPECT_FALSE(fs::exists(dir / "sil_ok.csv.part"));
  EXPECT_EQ(slurp(csv).find('#'), std::string::npos);
}

// A fault: exit 1, its cause and time on stderr, the rows so far in OUT.csv.part ending with
// "# incomplete: ...", no OUT.csv.
void expectSilFault(const std::string& args, const std::string& cause, const std::string& file,
                    long rows) {
  const fs::path dir = fs::path(exitModel().result.directory), csv = dir / file;
  const fs::path part = dir / (file + ".part");
  fs::remove(csv);
  fs::remove(part);
  std::string log;
  EXPECT_EQ(shell(q(exitModel().sil) + " " + args + " -o " + q(csv), &log), 1) << log;
  EXPECT_NE(log.find("error: " + cause), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(csv));
  const std::string text = slurp(part);
  const std::size_t hash = text.find("# incomplete: ");
  ASSERT_NE(hash, std::string::npos) << text;
  EXPECT_NE(text.find(cause, hash), std::string::npos) << text.substr(hash);
  EXPECT_EQ(text.back(), '\n');
  const Table t = readCsv(part);
  // Every row but the "# incomplete" line; times strictly increase (no row written twice).
  EXPECT_EQ(static_cast<long>(t.rows.size()) - 1, rows) << text.substr(0, 400);
  for (std::size_t k = 1; k + 1 < t.rows.size(); ++k) EXPECT_GT(t.rows[k][0], t.rows[k - 1][0]);
}

TEST(SilExit, FailedAssertionStopsWithExit1AndKeepsThePart) {
  expectSilFault("--stop 1 --interval 0.001 --set tAssert=0.0205", "assertion failed at t = 0.021",
                 "sil_assert.csv", 21);
  // Failing at the start: no row at all (and no t = 0 row twice).
  expectSilFault("--stop 1 --set tAssert=-1", "assertion failed at t = 0", "sil_assert0.csv", 0);
}

TEST(SilExit, NonFiniteValueStopsWithExit1) {
  expectSilFault("--stop 1 --interval 0.001 --set tNan=0.0105", "variable 'y' is", "sil_nan.csv",
                 11);
}

TEST(SilExit, UnconvergedStepStopsWithExit1) {
  // tau = -0.1 ms with a single Newton iteration and no rescue: the first step's update stays
  // above the tolerance.
  expectSilFault("--stop 1 --set tau=-1e-4 --newton 1 --rescue 0",
                 "the Newton iteration did not converge at t = 0.001", "sil_newton.csv", 1);
}

TEST(SilExit, SignalKeepsThePart) {
  const fs::path dir = fs::path(exitModel().result.directory), csv = dir / "sil_signal.csv";
  std::string log;
  EXPECT_EQ(shell(q(exitModel().sil) + " --stop 1e6 -o " + q(csv) +
                      " & pid=$!; sleep 0.3; kill -TERM $pid; wait $pid",
                  &log),
            143)
      << log;
  EXPECT_FALSE(fs::exists(csv));
  EXPECT_NE(slurp(dir / "sil_signal.csv.part")
                .find("# incomplete: the run stopped after the row at t = "),
            std::string::npos);
}

// ---- The FMU --------------------------------------------------------------------------------

std::string lastMessage;
void logger(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String message, ...) {
  char text[1024];
  va_list args;
  va_start(args, message);
  std::vsnprintf(text, sizeof text, message, args);
  va_end(args);
  lastMessage = text;
}
const fmi2CallbackFunctions kCallbacks = {logger, std::calloc, std::free, nullptr, nullptr};

// The ExitPaths FMU, unpacked and loaded as a master does.
struct Host {
  void* so = nullptr;
  std::string guid, description;
  template <class F>
  F* fn(const char* name) {
    void* p = dlsym(so, name);
    EXPECT_NE(p, nullptr) << name;
    return reinterpret_cast<F*>(p);
  }
  fmi2InstantiateTYPE* instantiate = nullptr;
  fmi2SetupExperimentTYPE* setup = nullptr;
  fmi2EnterInitializationModeTYPE* enter = nullptr;
  fmi2ExitInitializationModeTYPE* exit = nullptr;
  fmi2DoStepTYPE* doStep = nullptr;
  fmi2GetRealTYPE* getReal = nullptr;
  fmi2SetRealTYPE* setReal = nullptr;
  fmi2ResetTYPE* reset = nullptr;
  fmi2TerminateTYPE* terminate = nullptr;
  fmi2GetBooleanStatusTYPE* booleanStatus = nullptr;
  fmi2FreeInstanceTYPE* freeInstance = nullptr;
  fmi2ValueReference u = 0, x = 0, y = 0;

  Host() {
    std::string log;
    if (shell("command -v unzip", &log) != 0) return;
    const ExitModel& m = exitModel();
    // One folder per test: tests run in parallel share the generated folder.
    const fs::path dir = fs::path(m.result.directory) /
                         (std::string("unpacked_") +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    EXPECT_EQ(shell("cd " + q(dir) + " && unzip -q " + q(m.fmu), &log), 0) << log;
    description = slurp(dir / "modelDescription.xml");
    const std::size_t g = description.find("guid=\"") + 6;
    guid = description.substr(g, description.find('"', g) - g);
    so =
        dlopen((dir / "binaries/linux64" / (m.result.name + ".so")).c_str(), RTLD_NOW | RTLD_LOCAL);
    EXPECT_NE(so, nullptr) << dlerror();
    if (!so) return;
    instantiate = fn<fmi2InstantiateTYPE>("fmi2Instantiate");
    setup = fn<fmi2SetupExperimentTYPE>("fmi2SetupExperiment");
    enter = fn<fmi2EnterInitializationModeTYPE>("fmi2EnterInitializationMode");
    exit = fn<fmi2ExitInitializationModeTYPE>("fmi2ExitInitializationMode");
    doStep = fn<fmi2DoStepTYPE>("fmi2DoStep");
    getReal = fn<fmi2GetRealTYPE>("fmi2GetReal");
    setReal = fn<fmi2SetRealTYPE>("fmi2SetReal");
    reset = fn<fmi2ResetTYPE>("fmi2Reset");
    terminate = fn<fmi2TerminateTYPE>("fmi2Terminate");
    booleanStatus = fn<fmi2GetBooleanStatusTYPE>("fmi2GetBooleanStatus");
    freeInstance = fn<fmi2FreeInstanceTYPE>("fmi2FreeInstance");
    u = vr("u"), x = vr("x"), y = vr("y");
  }
  ~Host() {
    if (so) dlclose(so);
  }
  bool loaded() const { return so != nullptr; }
  fmi2ValueReference vr(const std::string& name) const {
    const std::size_t at = description.find("name=\"" + name + "\" valueReference=\"");
    EXPECT_NE(at, std::string::npos) << name;
    return static_cast<fmi2ValueReference>(std::stoul(description.substr(at + name.size() + 24)));
  }
  fmi2Component make() {
    fmi2Component c =
        instantiate("exit", fmi2CoSimulation, guid.c_str(), "", &kCallbacks, fmi2False, fmi2False);
    EXPECT_NE(c, nullptr);
    return c;
  }
  // Setup, initialisation mode (with the input at u if given) and its end.
  void start(fmi2Component c, const double* input = nullptr) {
    ASSERT_EQ(setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK) << lastMessage;
    ASSERT_EQ(enter(c), fmi2OK) << lastMessage;
    if (input) {
      ASSERT_EQ(setReal(c, &u, 1, input), fmi2OK) << lastMessage;
    }
    ASSERT_EQ(exit(c), fmi2OK) << lastMessage;
  }
  double get(fmi2Component c, fmi2ValueReference r) {
    double v = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(getReal(c, &r, 1, &v), fmi2OK) << lastMessage;
    return v;
  }
};

#define NEED_HOST(host) \
  Host host;            \
  if (!host.loaded()) GTEST_SKIP() << "unzip is not installed"

// The calls out of order, each refused with fmi2Error and a message; the instance goes
// on from the state it was in.
TEST(FmuStates, CallsOutOfOrderAreRefused) {
  NEED_HOST(h);
  fmi2Component c = h.make();
  double v = 0.0;
  const auto refused = [&](fmi2Status status, const char* function) {
    EXPECT_EQ(status, fmi2Error) << function;
    EXPECT_NE(lastMessage.find(std::string(function) + ": not allowed in the state"),
              std::string::npos)
        << function << ": " << lastMessage;
    lastMessage.clear();
  };
  // Instantiated: no values to read yet, no step, no end of an initialisation never begun.
  refused(h.getReal(c, &h.y, 1, &v), "fmi2GetReal");
  refused(h.doStep(c, 0.0, 1e-3, fmi2True), "fmi2DoStep");
  refused(h.exit(c), "fmi2ExitInitializationMode");
  refused(h.terminate(c), "fmi2Terminate");
  ASSERT_EQ(h.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
  ASSERT_EQ(h.enter(c), fmi2OK);
  refused(h.enter(c), "fmi2EnterInitializationMode");
  refused(h.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
  refused(h.doStep(c, 0.0, 1e-3, fmi2True), "fmi2DoStep");
  EXPECT_EQ(h.getReal(c, &h.y, 1, &v), fmi2OK);
  EXPECT_EQ(v, 5.0);
  ASSERT_EQ(h.exit(c), fmi2OK);
  // Stepping: a second end of the initialisation, a new one, or a new setup are refused.
  refused(h.exit(c), "fmi2ExitInitializationMode");
  refused(h.enter(c), "fmi2EnterInitializationMode");
  refused(h.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
  EXPECT_EQ(h.doStep(c, 0.0, 1e-3, fmi2True), fmi2OK) << lastMessage;
  ASSERT_EQ(h.terminate(c), fmi2OK);
  // Terminated: values can be read, nothing else goes on.
  EXPECT_EQ(h.getReal(c, &h.y, 1, &v), fmi2OK);
  refused(h.doStep(c, 1e-3, 1e-3, fmi2True), "fmi2DoStep");
  refused(h.setReal(c, &h.u, 1, &v), "fmi2SetReal");
  refused(h.terminate(c), "fmi2Terminate");
  // Reset goes back to instantiated.
  ASSERT_EQ(h.reset(c), fmi2OK);
  refused(h.getReal(c, &h.y, 1, &v), "fmi2GetReal");
  h.start(c);
  EXPECT_EQ(h.doStep(c, 0.0, 1e-3, fmi2True), fmi2OK) << lastMessage;
  h.freeInstance(c);
}

// After u = 6, a run and fmi2Reset, the next run is the one of a fresh instance, value for value
// (u back to its start value 1).
TEST(FmuStates, ResetRestoresEveryStartValue) {
  NEED_HOST(h);
  const auto run = [&](fmi2Component c, std::vector<double>* trace) {
    for (int k = 0; k < 200; ++k) {
      ASSERT_EQ(h.doStep(c, 2e-3 * k, 2e-3, fmi2True), fmi2OK) << lastMessage;
      trace->push_back(h.get(c, h.x));
      trace->push_back(h.get(c, h.y));
    }
  };
  fmi2Component fresh = h.make();
  h.start(fresh);
  std::vector<double> expected;
  run(fresh, &expected);
  fmi2Component c = h.make();
  const double six = 6.0;
  h.start(c, &six);
  std::vector<double> first;
  run(c, &first);
  EXPECT_NE(first, expected);
  ASSERT_EQ(h.reset(c), fmi2OK);
  h.start(c);
  EXPECT_EQ(h.get(c, h.u), 1.0);
  std::vector<double> again;
  run(c, &again);
  ASSERT_EQ(again.size(), expected.size());
  for (std::size_t k = 0; k < again.size(); ++k) ASSERT_EQ(again[k], expected[k]) << "value " << k;
  h.freeInstance(c);
  h.freeInstance(fresh);
}

TEST(FmuStates, NonFiniteInputIsRefusedAndANonFiniteStepIsAnError) {
  NEED_HOST(h);
  fmi2Component c = h.make();
  h.start(c);
  ASSERT_EQ(h.doStep(c, 0.0, 1e-3, fmi2True), fmi2OK);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), HUGE_VAL, -HUGE_VAL}) {
    lastMessage.clear();
    EXPECT_EQ(h.setReal(c, &h.u, 1, &bad), fmi2Error);
    EXPECT_NE(lastMessage.find("fmi2SetReal: the value of 'u' is not finite"), std::string::npos)
        << lastMessage;
    EXPECT_EQ(h.get(c, h.u), 1.0);
  }
  // The refused value changed nothing: the instance steps on.
  EXPECT_EQ(h.doStep(c, 1e-3, 1e-3, fmi2True), fmi2OK) << lastMessage;
  h.freeInstance(c);
  // A finite input whose step overflows (u = 1e308: x' = 1e309): fmi2Error, then the error state.
  c = h.make();
  h.start(c);
  const double huge = 1e308;
  ASSERT_EQ(h.setReal(c, &h.u, 1, &huge), fmi2OK);
  lastMessage.clear();
  EXPECT_EQ(h.doStep(c, 0.0, 1e-3, fmi2True), fmi2Error);
  EXPECT_FALSE(lastMessage.empty());
  EXPECT_EQ(h.doStep(c, 1e-3, 1e-3, fmi2True), fmi2Error);
  EXPECT_NE(lastMessage.find("not allowed in the state 'error'"), std::string::npos) << lastMessage;
  // So is an output that turns NaN, with the variable named.
  ASSERT_EQ(h.reset(c), fmi2OK);
  const fmi2ValueReference tNan = h.vr("tNan");
  const double at = 0.0105;
  ASSERT_EQ(h.setReal(c, &tNan, 1, &at), fmi2OK);
  h.start(c);
  fmi2Status status = fmi2OK;
  int k = 0;
  for (; k < 100 && status == fmi2OK; ++k) status = h.doStep(c, 1e-3 * k, 1e-3, fmi2True);
  EXPECT_EQ(status, fmi2Error);
  EXPECT_EQ(k, 11);
  EXPECT_NE(lastMessage.find("variable 'y' is not finite"), std::string::npos) << lastMessage;
  h.freeInstance(c);
}

// Whole multiples of the fixed step give the SIL's values bit for bit; other communication steps
// (0.5, 1.5, 2.5 and 0.999 of it, and a master's loop whose last step is cut by rounding) reach
// each communication point and agree with the closed form x = 1 - exp(-t / 0.1).
TEST(FmuStates, AnyPositiveCommunicationStep) {
  NEED_HOST(h);
  const fs::path csv = fs::path(exitModel().result.directory) / "fmu_sil.csv";
  std::string log;
  ASSERT_EQ(shell(q(exitModel().sil) + " --stop 0.5 --interval 0.002 -o " + q(csv), &log), 0)
      << log;
  const Table sil = readCsv(csv);
  {
    fmi2Component c = h.make();
    h.start(c);
    for (int k = 0; k < 250; ++k) {
      ASSERT_EQ(h.doStep(c, 2e-3 * k, 2e-3, fmi2True), fmi2OK) << lastMessage;
      const auto& row = sil.rows[static_cast<std::size_t>(k + 1)];
      ASSERT_EQ(h.get(c, h.x), row[sil.col("x")]) << "t = " << row[0];
    }
    h.freeInstance(c);
  }
  const double hFixed = 1e-3;
  for (double ratio : {0.5, 1.5, 2.5, 0.999, 0.7}) {
    fmi2Component c = h.make();
    h.start(c);
    const double step = ratio * hFixed, stop = 0.5;
    double t = 0.0, worst = 0.0;
    // As the FMU Compliance Checker steps: t += step, the last step cut to the stop time.
    while (t < stop - 1e-12) {
      const double hc = std::min(step, stop - t);
      ASSERT_EQ(h.doStep(c, t, hc, fmi2True), fmi2OK)
          << "ratio " << ratio << " t " << t << ": " << lastMessage;
      t += hc;
      worst = std::max(worst, std::abs(h.get(c, h.x) - (1.0 - std::exp(-t / 0.1))));
    }
    std::printf("communication step %.4g h: max |x - closed form| %.3g over %.3g s\n", ratio, worst,
                stop);
    EXPECT_LT(worst, 2e-6) << ratio;
    h.freeInstance(c);
  }
}

}  // namespace
}  // namespace pneumo
