// Results and files, as a user meets them with the `pneumo` binary: a full device or a file
// size limit never gives a truncated file that looks complete, -o never destroys an input, a
// FIFO, a device or a symbolic link, concurrent runs never mix their rows, codegen never
// replaces a file it did not write, inputs that are not regular files are refused before they
// are read, CSV headers are quoted as RFC 4180 says, bad numbers are usage errors, and a
// damaged --compile cache entry is compiled again instead of crashing the process.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/command_test.h"

namespace {

namespace fs = std::filesystem;

// x'' = -x from x = 0, x' = 1: x = sin t, v = cos t.
const char* kOscillator = R"mo(model Oscillator
  Real x(start = 0, fixed = true);
  Real v(start = 1, fixed = true);
equation
  der(x) = v;
  der(v) = -x;
end Oscillator;
)mo";

// y = 2 t, z = 3 t: another header and other rows than the oscillator's.
const char* kRamps = R"mo(model Ramps
  Real y(start = 0, fixed = true);
  Real z(start = 0, fixed = true);
equation
  der(y) = 2;
  der(z) = 3;
end Ramps;
)mo";

struct Csv {
  std::string header;
  std::vector<std::vector<double>> rows;
  std::vector<std::string> comments;
  bool wellFormed = true;
};

// Rows of numbers after the header; '#' lines apart (and only at the end).
Csv parseCsv(const std::string& text) {
  Csv csv;
  std::istringstream in(text);
  std::getline(in, csv.header);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#", 0) == 0) {
      csv.comments.push_back(line);
      continue;
    }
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
  if (!text.empty() && text.back() != '\n') csv.wellFormed = false;
  return csv;
}

// Every row on the 0.01 s grid and equal to sin t, cos t.
void expectOscillatorRows(const Csv& csv) {
  EXPECT_EQ(csv.header, "time,x,v");
  EXPECT_TRUE(csv.wellFormed);
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    const std::vector<double>& row = csv.rows[k];
    ASSERT_EQ(row.size(), 3u) << "row " << k;
    ASSERT_NEAR(row[0], 0.01 * static_cast<double>(k), 1e-9);
    ASSERT_NEAR(row[1], std::sin(row[0]), 1e-4) << "t = " << row[0];
    ASSERT_NEAR(row[2], std::cos(row[0]), 1e-4) << "t = " << row[0];
  }
}

// Files of dir whose names start with prefix.
std::vector<std::string> filesStartingWith(const fs::path& dir, const std::string& prefix) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().rfind(prefix, 0) == 0)
      names.push_back(e.path().filename().string());
  }
  return names;
}

class ResultsAndFiles : public pneumo::testing::CommandTest {
 protected:
  // Runs a shell command line in the scratch folder ('PNEUMO ' stands for the binary); stdout and
  // stderr are kept unless the command redirects them itself.
  int shell(const std::string& line) {
    std::string command = line;
    for (std::size_t p; (p = command.find("PNEUMO ")) != std::string::npos;) {
      command.replace(p, 7, std::string("'") + PNEUMO_EXE + "' ");
    }
    const std::string full = "cd '" + dir_.string() + "' && (" + command + ") 2>stderr.txt";
    const int status = std::system(full.c_str());
    out_ = slurp(dir_ / "stdout.txt");
    err_ = slurp(dir_ / "stderr.txt");
    if (status == -1 || !WIFEXITED(status)) return -1;
    return WEXITSTATUS(status);
  }

  // Runs pneumo with args under a file size limit (SIGXFSZ ignored, so a write past it fails
  // with EFBIG as on a full device); returns its exit code.
  int runWithFileSizeLimit(const std::vector<std::string>& args, rlim_t limit) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (::chdir(dir_.c_str()) != 0) ::_exit(127);
      // Standard output to /dev/null: the limit is for the result file.
      const int out = ::open("/dev/null", O_WRONLY);
      const int err = ::open("stderr.txt", O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(out, 1);
      ::dup2(err, 2);
      ::signal(SIGXFSZ, SIG_IGN);
      struct rlimit rl {
        limit, limit
      };
      ::setrlimit(RLIMIT_FSIZE, &rl);
      std::vector<std::string> copy = args;
      std::string exe = PNEUMO_EXE;
      std::vector<char*> argv{exe.data()};
      for (std::string& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    out_ = slurp(dir_ / "stdout.txt");
    err_ = slurp(dir_ / "stderr.txt");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

// ---- 1. A full device -------------------------------------------------------------------

TEST_F(ResultsAndFiles, FlattenAndCheckOnAFullStandardOutputFail) {
  write("osc.mo", kOscillator);
  EXPECT_EQ(shell("PNEUMO flatten osc.mo > /dev/full"), 1) << err_;
  EXPECT_NE(err_.find("cannot write to standard output: No space left on device"),
            std::string::npos)
      << err_;
  EXPECT_EQ(shell("PNEUMO check osc.mo > /dev/full"), 1) << err_;
  EXPECT_NE(err_.find("cannot write to standard output: No space left on device"),
            std::string::npos)
      << err_;
}

TEST_F(ResultsAndFiles, SimulateOnAFullStandardOutputOrDeviceFails) {
  write("osc.mo", kOscillator);
  EXPECT_EQ(shell("PNEUMO simulate osc.mo --stop 10 --interval 0.01 > /dev/full"), 1) << err_;
  EXPECT_NE(err_.find("cannot write standard output: No space left on device"), std::string::npos)
      << err_;
  // -o onto the device writes through to it (and the device stays a device).
  EXPECT_EQ(shell("PNEUMO simulate osc.mo --stop 10 --interval 0.01 -o /dev/full >stdout.txt"), 1)
      << err_;
  EXPECT_NE(err_.find("cannot write '/dev/full': No space left on device"), std::string::npos)
      << err_;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_TRUE(filesStartingWith("/dev", "full.part").empty());
}

// A file that cannot grow (a file size limit: EFBIG, the same path as ENOSPC) keeps its
// whole rows in out.csv.part with the line that says why, and exits 1.
TEST_F(ResultsAndFiles, SimulateThatCannotWriteKeepsThePartWithItsLine) {
  write("osc.mo", kOscillator);
  const rlim_t limit = 40000;
  const int code = runWithFileSizeLimit(
      {"simulate", "osc.mo", "--stop", "100", "--interval", "0.01", "-o", "out.csv"}, limit);
  EXPECT_EQ(code, 1) << err_;
  EXPECT_NE(err_.find("pneumo: error: cannot write 'out.csv': File too large"), std::string::npos)
      << err_;
  EXPECT_NE(err_.find("the rows computed until then are in 'out.csv.part' (incomplete)"),
            std::string::npos)
      << err_;
  EXPECT_FALSE(fs::exists(dir_ / "out.csv"));
  ASSERT_TRUE(fs::exists(dir_ / "out.csv.part"));
  EXPECT_LE(fs::file_size(dir_ / "out.csv.part"), limit);
  EXPECT_TRUE(filesStartingWith(dir_, "out.csv.part.").empty());
  const Csv csv = parseCsv(slurp(dir_ / "out.csv.part"));
  ASSERT_GT(csv.rows.size(), 100u);
  expectOscillatorRows(csv);
  ASSERT_EQ(csv.comments.size(), 1u);
  char expected[160];
  std::snprintf(expected, sizeof expected,
                "# incomplete: the run stopped after the row at t = %g: cannot write 'out.csv': "
                "File too large",
                csv.rows.back()[0]);
  EXPECT_EQ(csv.comments[0], expected);
}

// The same on a really full file system: a 64 KiB tmpfs mounted in a private user and mount
// namespace (unshare -rm; skipped where the system does not allow one).
TEST_F(ResultsAndFiles, SimulateOnAFullFileSystemKeepsThePartWithItsLine) {
  write("osc.mo", kOscillator);
  if (shell("mkdir -p tiny && unshare -rm sh -c 'mount -t tmpfs -o size=64k tmpfs tiny' "
            ">stdout.txt") != 0) {
    GTEST_SKIP() << "no private mount namespace here: " << err_;
  }
  const int code = shell(
      "unshare -rm sh -c \"mount -t tmpfs -o size=64k tmpfs tiny && PNEUMO simulate osc.mo --stop "
      "200 "
      "--interval 0.01 -o tiny/out.csv >stdout.txt; code=\\$?; ls tiny > listing.txt; cp "
      "tiny/out.csv.part kept.csv; "
      "exit \\$code\"");
  EXPECT_EQ(code, 1) << err_;
  EXPECT_NE(err_.find("cannot write 'tiny/out.csv': No space left on device"), std::string::npos)
      << err_;
  EXPECT_EQ(slurp(dir_ / "listing.txt"), "out.csv.part\n");
  const Csv csv = parseCsv(slurp(dir_ / "kept.csv"));
  ASSERT_GT(csv.rows.size(), 100u);
  expectOscillatorRows(csv);
  ASSERT_EQ(csv.comments.size(), 1u);
  EXPECT_NE(csv.comments[0].find("cannot write 'tiny/out.csv': No space left on device"),
            std::string::npos);
}

TEST_F(ResultsAndFiles, OptimizeThatCannotWriteItsTablesFails) {
  const std::string model = std::string(PNEUMO_SOURCE_DIR) + "/examples/optim/BrysonDenham.mo";
  // Through symbolic links onto the full device.
  fs::create_symlink("/dev/full", dir_ / "bd.csv");
  fs::create_symlink("/dev/full", dir_ / "bd_inputs.csv");
  EXPECT_EQ(shell("PNEUMO optimize '" + model + "' --intervals 10 -o bd.csv >stdout.txt"), 1)
      << err_;
  EXPECT_NE(err_.find("cannot write 'bd.csv': No space left on device"), std::string::npos) << err_;
  EXPECT_TRUE(fs::is_symlink(dir_ / "bd.csv"));
  // A regular file that cannot grow: the table is kept as .part with its line.
  fs::remove(dir_ / "bd.csv");
  fs::remove(dir_ / "bd_inputs.csv");
  EXPECT_EQ(runWithFileSizeLimit({"optimize", model, "--intervals", "50", "-o", "bd.csv"}, 3000), 1)
      << err_;
  EXPECT_NE(err_.find("cannot write 'bd.csv': File too large"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "bd.csv"));
  const Csv csv = parseCsv(slurp(dir_ / "bd.csv.part"));
  EXPECT_EQ(csv.header.rfind("time,", 0), 0u) << csv.header;
  EXPECT_TRUE(csv.wellFormed);
  ASSERT_EQ(csv.comments.size(), 1u);
  EXPECT_NE(csv.comments[0].find("File too large"), std::string::npos);
}

// ---- 2. -o naming an input --------------------------------------------------------------

TEST_F(ResultsAndFiles, OutputNamingAnInputIsRefusedBeforeTheRun) {
  write("osc.mo", kOscillator);
  const std::string model = slurp(dir_ / "osc.mo");
  EXPECT_EQ(run("simulate osc.mo -o osc.mo"), 2) << err_;
  EXPECT_NE(err_.find("-o 'osc.mo' is the input file"), std::string::npos) << err_;
  // The same file by another name: a hard link, a path through the folder.
  fs::create_hard_link(dir_ / "osc.mo", dir_ / "linked.csv");
  EXPECT_EQ(run("simulate osc.mo -o linked.csv"), 2) << err_;
  EXPECT_EQ(run("simulate osc.mo -o ./../" + dir_.filename().string() + "/osc.mo"), 2) << err_;
  EXPECT_EQ(slurp(dir_ / "osc.mo"), model);
  // A library class in a file next to the model.
  write("Lag.mo",
        "block Lag\n  input Real u;\n  Real y(start = 0, fixed = true);\nequation\n  der(y) = u - "
        "y;\nend Lag;\n");
  write("top.mo", "model Top\n  Lag lag(u = 1);\nend Top;\n");
  const std::string lag = slurp(dir_ / "Lag.mo");
  EXPECT_EQ(run("simulate top.mo -o Lag.mo"), 2) << err_;
  EXPECT_EQ(slurp(dir_ / "Lag.mo"), lag);
  // The --guess file of optimize.
  const std::string bd = std::string(PNEUMO_SOURCE_DIR) + "/examples/optim/BrysonDenham.mo";
  ASSERT_EQ(run("optimize '" + bd + "' --intervals 10 -o guess.csv"), 0) << err_;
  const std::string guess = slurp(dir_ / "guess.csv");
  EXPECT_EQ(run("optimize '" + bd + "' --intervals 10 --guess guess.csv -o guess.csv"), 2) << err_;
  EXPECT_EQ(slurp(dir_ / "guess.csv"), guess);
}

// ---- 3. FIFOs, devices, symbolic links ------------------------------------------------------

TEST_F(ResultsAndFiles, OutputOntoAFifoWritesThroughIt) {
  write("osc.mo", kOscillator);
  ASSERT_EQ(::mkfifo((dir_ / "pipe").c_str(), 0644), 0);
  // The reader copies what comes through the FIFO (and gives up should no writer come).
  std::thread reader([&] {
    std::system(("timeout 15 cat '" + (dir_ / "pipe").string() + "' > '" +
                 (dir_ / "copy.csv").string() + "'")
                    .c_str());
  });
  const int code = run("simulate osc.mo --stop 5 --interval 0.01 -o pipe");
  reader.join();
  EXPECT_EQ(code, 0) << err_;
  struct stat st {};
  ASSERT_EQ(::lstat((dir_ / "pipe").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  const Csv csv = parseCsv(slurp(dir_ / "copy.csv"));
  EXPECT_EQ(csv.rows.size(), 501u);
  expectOscillatorRows(csv);
  EXPECT_TRUE(filesStartingWith(dir_, "pipe.part").empty());
}

TEST_F(ResultsAndFiles, OutputOntoADeviceNodeWritesThroughIt) {
  write("osc.mo", kOscillator);
  // A null device of our own (major 1, minor 3), so that the system's /dev/null is never at risk.
  if (::mknod((dir_ / "null").c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0)
    GTEST_SKIP() << "mknod needs root";
  EXPECT_EQ(run("simulate osc.mo --stop 1 -o null"), 0) << err_;
  struct stat st {};
  ASSERT_EQ(::lstat((dir_ / "null").c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_EQ(st.st_rdev, makedev(1, 3));
  EXPECT_TRUE(filesStartingWith(dir_, "null.").empty());
}

TEST_F(ResultsAndFiles, OutputOntoASymbolicLinkWritesItsTarget) {
  write("osc.mo", kOscillator);
  fs::create_directories(dir_ / "results");
  fs::create_symlink("results/latest.csv", dir_ / "latest.csv");
  EXPECT_EQ(run("simulate osc.mo --stop 1 --interval 0.01 -o latest.csv"), 0) << err_;
  EXPECT_TRUE(fs::is_symlink(dir_ / "latest.csv"));
  const Csv csv = parseCsv(slurp(dir_ / "results" / "latest.csv"));
  EXPECT_EQ(csv.rows.size(), 101u);
  expectOscillatorRows(csv);
  // Again, onto the existing target; nothing is left beside the link or the target.
  EXPECT_EQ(run("simulate osc.mo --stop 2 --interval 0.01 -o latest.csv"), 0) << err_;
  EXPECT_TRUE(fs::is_symlink(dir_ / "latest.csv"));
  EXPECT_EQ(parseCsv(slurp(dir_ / "results" / "latest.csv")).rows.size(), 201u);
  EXPECT_EQ(filesStartingWith(dir_, "latest.csv").size(), 1u);
  EXPECT_EQ(filesStartingWith(dir_ / "results", "latest.csv").size(), 1u);
}

// ---- 4. Concurrent runs with the same -o ---------------------------------------------------

TEST_F(ResultsAndFiles, ConcurrentRunsWithTheSameOutputEachWriteAWholeFile) {
  write("osc.mo", kOscillator);
  write("ramps.mo", kRamps);
  const int code = shell(
      "(PNEUMO simulate osc.mo --stop 1000 --interval 0.01 --rtol 1e-9 -o out.csv 2>err1.txt; echo "
      "$? > code1.txt) & "
      "(PNEUMO simulate ramps.mo --stop 1000 --interval 0.01 -o out.csv 2>err2.txt; echo $? > "
      "code2.txt) & wait");
  ASSERT_EQ(code, 0);
  EXPECT_EQ(slurp(dir_ / "code1.txt"), "0\n") << slurp(dir_ / "err1.txt");
  EXPECT_EQ(slurp(dir_ / "code2.txt"), "0\n") << slurp(dir_ / "err2.txt");
  // The file is one run's whole result (the one renamed last), not a mixture.
  const Csv csv = parseCsv(slurp(dir_ / "out.csv"));
  ASSERT_TRUE(csv.wellFormed);
  ASSERT_EQ(csv.rows.size(), 100001u);
  EXPECT_TRUE(csv.comments.empty());
  if (csv.header == "time,x,v") {
    expectOscillatorRows(csv);
  } else {
    ASSERT_EQ(csv.header, "time,y,z");
    for (const std::vector<double>& row : csv.rows) {
      ASSERT_NEAR(row[1], 2 * row[0], 1e-6);
      ASSERT_NEAR(row[2], 3 * row[0], 1e-6);
    }
  }
  EXPECT_EQ(filesStartingWith(dir_, "out.csv").size(), 1u);
}

// ---- 5. codegen -o DIR --------------------------------------------------------------------

TEST_F(ResultsAndFiles, CodegenNeverReplacesAFileItDidNotWrite) {
  write("osc.mo", kOscillator);
  fs::create_directories(dir_ / "project");
  write("project/CMakeLists.txt", "# the user's own build\n");
  // A folder with files and no manifest: refused before anything is generated.
  EXPECT_EQ(run("codegen osc.mo --step 1e-3 -o project"), 2) << err_;
  EXPECT_NE(err_.find("pneumo did not write"), std::string::npos) << err_;
  // --force writes beside the user's files, but never over one.
  EXPECT_EQ(run("codegen osc.mo --step 1e-3 -o project --force"), 1) << err_;
  EXPECT_NE(err_.find("CMakeLists.txt"), std::string::npos) << err_;
  EXPECT_EQ(slurp(dir_ / "project" / "CMakeLists.txt"), "# the user's own build\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "project"), fs::directory_iterator()), 1);
  // A folder of its own is written with a manifest, and written again.
  ASSERT_EQ(run("codegen osc.mo --step 1e-3 -o gen"), 0) << err_;
  const std::string manifest = slurp(dir_ / "gen" / "pneumo-manifest.txt");
  EXPECT_NE(manifest.find("\nCMakeLists.txt\n"), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("\ngen_model.h\n"), std::string::npos) << manifest;
  write("gen/notes.txt", "the user's notes\n");
  ASSERT_EQ(run("codegen osc.mo --step 1e-3 -o gen"), 0) << err_;
  EXPECT_EQ(slurp(dir_ / "gen" / "notes.txt"), "the user's notes\n");
  EXPECT_EQ(slurp(dir_ / "gen" / "pneumo-manifest.txt"), manifest);
  EXPECT_TRUE(filesStartingWith(dir_ / "gen", ".pneumo-staging").empty());
  // Files of an FMU are removed by a run without --fmu (and their folders with them).
  ASSERT_EQ(run("codegen osc.mo --step 1e-3 --fmu -o gen"), 0) << err_;
  EXPECT_TRUE(fs::exists(dir_ / "gen" / "gen.fmu"));
  EXPECT_NE(slurp(dir_ / "gen" / "pneumo-manifest.txt").find("\nbinaries/linux64/gen.so\n"),
            std::string::npos);
  ASSERT_EQ(run("codegen osc.mo --step 1e-3 -o gen"), 0) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "gen" / "gen.fmu"));
  EXPECT_FALSE(fs::exists(dir_ / "gen" / "binaries"));
  EXPECT_FALSE(fs::exists(dir_ / "gen" / "fmi2"));
  EXPECT_EQ(slurp(dir_ / "gen" / "pneumo-manifest.txt"), manifest);
  EXPECT_EQ(slurp(dir_ / "gen" / "notes.txt"), "the user's notes\n");
  // A file the manifest does not list is not replaced, even in the folder of its own.
  fs::remove(dir_ / "gen" / "gen_model.h");
  write("gen/gen_model.h", "// the user's header\n");
  std::string edited = slurp(dir_ / "gen" / "pneumo-manifest.txt");
  edited.erase(edited.find("gen_model.h\n"), 12);
  write("gen/pneumo-manifest.txt", edited);
  EXPECT_EQ(run("codegen osc.mo --step 1e-3 -o gen"), 1) << err_;
  EXPECT_EQ(slurp(dir_ / "gen" / "gen_model.h"), "// the user's header\n");
}

// ---- 6. Inputs that are not regular files --------------------------------------------------

TEST_F(ResultsAndFiles, ModelsThatAreNotRegularFilesAreRefusedBeforeTheyAreRead) {
  for (const char* device : {"/dev/zero", "/dev/urandom"}) {
    EXPECT_EQ(shell(std::string("timeout 20 PNEUMO check ") + device + " >stdout.txt"), 1)
        << device << err_;
    EXPECT_NE(err_.find(std::string("cannot read '") + device +
                        "': it is a character device, not a regular file"),
              std::string::npos)
        << err_;
  }
  ASSERT_EQ(::mkfifo((dir_ / "fifo.mo").c_str(), 0644), 0);
  EXPECT_EQ(shell("timeout 20 PNEUMO check fifo.mo >stdout.txt"), 1) << err_;
  EXPECT_NE(err_.find("it is a FIFO (named pipe), not a regular file"), std::string::npos) << err_;
  fs::create_directories(dir_ / "folder.mo");
  EXPECT_EQ(run("check folder.mo"), 1) << err_;
  EXPECT_NE(err_.find("it is a folder, not a regular file"), std::string::npos) << err_;
  // A file larger than 64 MiB (sparse: nothing is written).
  { std::ofstream(dir_ / "huge.mo") << "model M\n"; }
  fs::resize_file(dir_ / "huge.mo", (64ull << 20) + 1);
  EXPECT_EQ(run("check huge.mo"), 1) << err_;
  EXPECT_NE(err_.find("it is larger than 64 MiB"), std::string::npos) << err_;
  // The --guess file of optimize.
  const std::string bd = std::string(PNEUMO_SOURCE_DIR) + "/examples/optim/BrysonDenham.mo";
  EXPECT_EQ(shell("timeout 20 PNEUMO optimize '" + bd + "' --guess /dev/zero >stdout.txt"), 1)
      << err_;
  EXPECT_NE(err_.find("--guess: cannot read '/dev/zero': it is a character device"),
            std::string::npos)
      << err_;
}

// ---- 7. Headers, numbers, -o, the compile cache ---------------------------------------------

TEST_F(ResultsAndFiles, HeaderFieldsAreQuotedAsRfc4180Says) {
  write("q.mo",
        "model Q\n  Real 'a,b'(start = 1, fixed = true);\n  Real 'say \"hi\"'(start = 0, fixed = "
        "true);\n"
        "equation\n  der('a,b') = 0;\n  der('say \"hi\"') = 1;\nend Q;\n");
  ASSERT_EQ(run("simulate q.mo --stop 1 --interval 0.5 -o q.csv"), 0) << err_;
  const std::string text = slurp(dir_ / "q.csv");
  EXPECT_EQ(text.substr(0, text.find('\n')), "time,\"'a,b'\",\"'say \"\"hi\"\"'\"");
  // Three fields on every line.
  const Csv csv = parseCsv(text.substr(text.find('\n') + 1).insert(0, "h\n"));
  ASSERT_EQ(csv.rows.size(), 3u);
  for (const std::vector<double>& row : csv.rows) EXPECT_EQ(row.size(), 3u);
}

TEST_F(ResultsAndFiles, NonFiniteOrNonPositiveNumbersAreUsageErrors) {
  write("osc.mo", kOscillator);
  for (const char* option : {"--stop inf", "--stop nan", "--interval inf", "--interval -0.1",
                             "--start -inf", "--rtol 0", "--rtol inf", "--rtol 1", "--rtol -1e-6",
                             "--atol 0", "--atol -1", "--atol nan", "--set x=inf"}) {
    EXPECT_EQ(run(std::string("simulate osc.mo -o out.csv ") + option), 2)
        << option << ": " << err_;
    EXPECT_NE(err_.find("pneumo: error: "), std::string::npos) << err_;
    EXPECT_TRUE(filesStartingWith(dir_, "out.csv").empty()) << option;
  }
  for (const char* option : {"--step inf", "--step 0", "--newton 2.5", "--substeps nan"}) {
    EXPECT_EQ(run(std::string("codegen osc.mo -o gen ") + option), 2) << option << ": " << err_;
  }
  EXPECT_FALSE(fs::exists(dir_ / "gen"));
}

TEST_F(ResultsAndFiles, EmptyOrFolderOutputIsRefusedBeforeTheRun) {
  write("osc.mo", kOscillator);
  // A long run: refused at once, nothing written.
  EXPECT_EQ(run("simulate osc.mo --stop 1e6 --interval 0.01 -o ''"), 2) << err_;
  EXPECT_NE(err_.find("-o needs a file name"), std::string::npos) << err_;
  fs::create_directories(dir_ / "results");
  EXPECT_EQ(run("simulate osc.mo --stop 1e6 --interval 0.01 -o results"), 2) << err_;
  EXPECT_NE(err_.find("-o 'results' is a folder"), std::string::npos) << err_;
  EXPECT_EQ(run("simulate osc.mo --stop 1e6 --interval 0.01 -o new/"), 2) << err_;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()),
            4);  // osc.mo, results, stdout, stderr
  EXPECT_TRUE(fs::is_empty(dir_ / "results"));
  EXPECT_EQ(run("codegen osc.mo -o ''"), 2) << err_;
  EXPECT_EQ(run("codegen osc.mo -o osc.mo"), 2) << err_;
}

TEST_F(ResultsAndFiles, ADamagedCompileCacheEntryIsCompiledAgain) {
  write("osc.mo", kOscillator);
  const std::string env = "PNEUMO_CACHE='" + (dir_ / "cache").string() + "' ";
  ASSERT_EQ(
      shell(env + "PNEUMO simulate osc.mo --stop 2 --compile --stats -o first.csv >stdout.txt"), 0)
      << err_;
  ASSERT_NE(err_.find("native=compiled"), std::string::npos) << err_;
  std::vector<std::string> objects;
  for (const fs::directory_entry& e : fs::directory_iterator(dir_ / "cache")) {
    if (e.path().extension() == ".so") objects.push_back(e.path().string());
  }
  ASSERT_EQ(objects.size(), 1u);
  ASSERT_EQ(
      shell(env + "PNEUMO simulate osc.mo --stop 2 --compile --stats -o cached.csv >stdout.txt"), 0)
      << err_;
  EXPECT_NE(err_.find("native=cached"), std::string::npos) << err_;
  // Truncated (as by a full disk or a crash): mapping it would end the process with SIGBUS.
  fs::resize_file(objects[0], fs::file_size(objects[0]) / 2);
  ASSERT_EQ(
      shell(env + "PNEUMO simulate osc.mo --stop 2 --compile --stats -o again.csv >stdout.txt"), 0)
      << err_;
  EXPECT_NE(err_.find("are damaged"), std::string::npos) << err_;
  EXPECT_NE(err_.find("native=compiled"), std::string::npos) << err_;
  EXPECT_EQ(slurp(dir_ / "again.csv"), slurp(dir_ / "first.csv"));
  // Altered in place, same size.
  {
    std::fstream f(objects[0], std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(objects[0]) / 2));
    f.put('\x5a').put('\xa5');
  }
  ASSERT_EQ(
      shell(env + "PNEUMO simulate osc.mo --stop 2 --compile --stats -o third.csv >stdout.txt"), 0)
      << err_;
  EXPECT_NE(err_.find("native=compiled"), std::string::npos) << err_;
  EXPECT_EQ(slurp(dir_ / "third.csv"), slurp(dir_ / "first.csv"));
}

}  // namespace
