// `pneumo regress LIBDIR --reference REFDIR [--only PATTERN] [-j N] [--update] [-L DIR]
// [--timeout S]`: every example class with a reference folder simulated and compared
// (pneumo/regress.h), one line per example and a summary.
//
// Each example runs in a child process of its own (fork), at most N at once: a crash, a hang
// or a run past the time limit ends that child only and is reported as "fails"; the others go
// on. A child sends its verdict through a pipe as one line; the lines are printed in the order
// of the class names.
#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/cli/commands.h"
#include "engine/cli/csv_writer.h"
#include "engine/cli/output_file.h"
#include "pneumo/regress.h"

namespace pneumo::cli {

namespace {

struct RegressArguments {
  std::string libraryDir, referenceDir;
  std::vector<std::string> only;
  std::vector<std::string> libraryPaths;
  int jobs = 1;
  bool update = false;
  double timeoutSeconds = 120;
};

RegressArguments parseRegress(const std::vector<std::string>& rest) {
  RegressArguments args;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const std::string& a = rest[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= rest.size()) throw UsageError(a + " needs a value");
      return rest[++i];
    };
    if (a == "--reference")
      args.referenceDir = value();
    else if (a == "--only") {
      for (std::string& p : listArgument(value())) args.only.push_back(std::move(p));
    } else if (a == "-j" || a == "--jobs")
      args.jobs =
          countArgument(a, value(), 1, 256, a + " takes a number of parallel runs, 1 to 256");
    else if (a.size() > 2 && a.compare(0, 2, "-j") == 0)
      args.jobs =
          countArgument("-j", a.substr(2), 1, 256, "-j takes a number of parallel runs, 1 to 256");
    else if (a == "--update")
      args.update = true;
    else if (a == "--timeout")
      args.timeoutSeconds = positiveArgument(a, value(), 1e6);
    else if (a == "-L")
      args.libraryPaths.push_back(value());
    else if (a.size() > 2 && a.compare(0, 2, "-L") == 0)
      args.libraryPaths.push_back(a.substr(2));
    else if (!a.empty() && a[0] == '-')
      throw UsageError("unknown option '" + a + "' for regress");
    else if (args.libraryDir.empty())
      args.libraryDir = a;
    else
      throw UsageError("unexpected argument '" + a +
                       "' (regress reads one library folder; add "
                       "others with -L DIR)");
  }
  if (args.libraryDir.empty())
    throw UsageError("missing library folder: pneumo regress LIBDIR --reference REFDIR");
  if (args.referenceDir.empty())
    throw UsageError("missing --reference REFDIR (the folder of reference results)");
  return args;
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

// 0.548173 as "54.8 %" (never "100.0 %" for a share below 1).
std::string percent(double share) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", std::min(std::floor(share * 1000.0) / 10.0, 100.0));
  return text;
}

// One line of text: tabs and newlines become blanks (the child's line is split at tabs).
std::string oneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\t' || c == '\r') c = ' ';
  }
  return text;
}

std::string deviationText(const CaseResult& r) {
  const SignalDeviation& d = r.signals[static_cast<std::size_t>(r.worst)];
  return d.signal + " at t = " + number(d.time) + ": pneumo " + number(d.value) + " vs reference " +
         number(d.reference) + " (tolerance " + number(d.tolerance) + ", " + percent(d.share) +
         " of the points within +-" + number(r.window) + " s)";
}

std::string shortest(double v) {
  char text[32];
  auto [end, ec] = std::to_chars(text, text + sizeof text, v);
  return ec == std::errc() ? std::string(text, end) : number(v);
}

// pneumo's result in the reference layout: Name.csv and comparisonSignals.txt, each written to
// a temporary file beside it and renamed when complete (a reader never sees half a file).
void writeReference(const ReferenceCase& c, const Table& table) {
  OutputFile csv(c.csv);
  std::string line = "\"time\"";
  for (const std::string& name : table.names) {
    line += ",\"";
    line += name;
    line += '"';
  }
  csv.write(line + "\n");
  for (std::size_t r = 0; r < table.rows(); ++r) {
    line = shortest(table.time[r]);
    for (const std::vector<double>& column : table.columns) {
      line += ',';
      line += shortest(column[r]);
    }
    csv.write(line + "\n");
  }
  OutputFile signals(c.signalsFile);
  std::string text = "time\n";
  for (const std::string& name : table.names) text += name + "\n";
  signals.write(text);
  csv.commit();
  signals.commit();
}

// The child's work: run one case (and write its result with --update); its verdict line.
std::string runCase(const ReferenceCase& c, const RegressArguments& args) {
  RegressOptions options;
  options.libraryPaths.push_back(args.libraryDir);
  options.libraryPaths.insert(options.libraryPaths.end(), args.libraryPaths.begin(),
                              args.libraryPaths.end());
  options.simulateOnly = args.update;
  CaseResult r = runReferenceCase(c, options);
  if (r.verdict != Verdict::Fails && args.update) {
    try {
      writeReference(c, r.result);
      return "updated\t" + std::to_string(r.result.rows()) + " rows";
    } catch (const OutputError& e) {
      return std::string("fails\t") + oneLine(e.what());
    }
  }
  switch (r.verdict) {
    case Verdict::Match:
      return "match\t";
    case Verdict::Differs:
      return "differs\t" + oneLine(deviationText(r));
    case Verdict::Fails:
      break;
  }
  return "fails\t" + oneLine(r.error);
}

struct Outcome {
  std::string verdict;  // match, differs, fails, updated
  std::string detail;
  double seconds = 0;     // wall time, from the start of the child to its verdict
  double cpuSeconds = 0;  // the child's user and system time
};

struct Child {
  pid_t pid = -1;
  int fd = -1;
  std::size_t index = 0;
  std::chrono::steady_clock::time_point start;
  std::string text;
};

// Starts case index in a child process; its verdict comes through child.fd.
Child startChild(const std::vector<ReferenceCase>& cases, std::size_t index,
                 const RegressArguments& args) {
  int pipeFds[2];
  if (pipe(pipeFds) != 0)
    throw CommandError(std::string("cannot create a pipe: ") + std::strerror(errno));
  std::fflush(stdout);
  std::fflush(stderr);
  Child child;
  child.index = index;
  child.start = std::chrono::steady_clock::now();
  child.pid = fork();
  if (child.pid < 0) {
    const int error = errno;
    close(pipeFds[0]);
    close(pipeFds[1]);
    throw CommandError(std::string("cannot start a process: ") + std::strerror(error));
  }
  if (child.pid == 0) {
    close(pipeFds[0]);
    std::string line;
    try {
      line = runCase(cases[index], args);
    } catch (const std::exception& e) {
      line = std::string("fails\tinternal error: ") + oneLine(e.what());
    }
    line += "\n";
    const char* p = line.data();
    std::size_t left = line.size();
    while (left > 0) {
      const ssize_t n = write(pipeFds[1], p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    // Without the parent's atexit handlers and stdio buffers (they are the parent's to flush).
    _exit(0);
  }
  close(pipeFds[1]);
  child.fd = pipeFds[0];
  return child;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The verdict of a child that has closed its pipe (or was stopped).
Outcome finish(Child& child, bool timedOut, double timeout) {
  Outcome out;
  out.seconds = secondsSince(child.start);
  if (timedOut) kill(child.pid, SIGKILL);
  int status = 0;
  rusage usage{};
  while (wait4(child.pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  out.cpuSeconds = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                   1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  close(child.fd);
  const std::size_t tab = child.text.find('\t');
  const std::size_t end = child.text.find('\n');
  if (timedOut) {
    out.verdict = "fails";
    out.detail = "no result within the time limit of " + number(timeout) + " s (--timeout)";
  } else if (tab == std::string::npos || end == std::string::npos) {
    out.verdict = "fails";
    out.detail = WIFSIGNALED(status)
                     ? "the run crashed (signal " + std::to_string(WTERMSIG(status)) + ", " +
                           strsignal(WTERMSIG(status)) + ")"
                     : "the run ended without a result (exit status " +
                           std::to_string(WEXITSTATUS(status)) + ")";
  } else {
    out.verdict = child.text.substr(0, tab);
    out.detail = child.text.substr(tab + 1, end - tab - 1);
  }
  return out;
}

// Runs every case, at most args.jobs at once; their outcomes by index, printed in order as
// they become known.
std::vector<Outcome> runAll(const std::vector<ReferenceCase>& cases, const RegressArguments& args,
                            const std::function<void(std::size_t, const Outcome&)>& print) {
  std::vector<std::optional<Outcome>> done(cases.size());
  std::vector<Child> running;
  std::size_t next = 0, printed = 0;
  while (printed < cases.size()) {
    while (next < cases.size() && running.size() < static_cast<std::size_t>(args.jobs)) {
      running.push_back(startChild(cases, next++, args));
    }
    std::vector<pollfd> fds;
    double wait = args.timeoutSeconds;
    for (const Child& c : running) {
      fds.push_back({c.fd, POLLIN, 0});
      wait = std::min(wait, args.timeoutSeconds - secondsSince(c.start));
    }
    const int ms = static_cast<int>(std::clamp(wait * 1000.0 + 1.0, 0.0, 60000.0));
    if (poll(fds.data(), fds.size(), ms) < 0 && errno != EINTR)
      throw CommandError(std::string("poll failed: ") + std::strerror(errno));
    for (std::size_t k = running.size(); k-- > 0;) {
      Child& c = running[k];
      bool closed = false;
      if (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) {
        char buffer[4096];
        const ssize_t n = read(c.fd, buffer, sizeof buffer);
        if (n > 0)
          c.text.append(buffer, static_cast<std::size_t>(n));
        else if (n == 0 || errno != EINTR)
          closed = true;
      }
      const bool late = !closed && secondsSince(c.start) >= args.timeoutSeconds;
      if (closed || late) {
        done[c.index] = finish(c, late, args.timeoutSeconds);
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
      }
    }
    while (printed < cases.size() && done[printed]) {
      print(printed, *done[printed]);
      ++printed;
    }
  }
  std::vector<Outcome> outcomes;
  for (std::optional<Outcome>& o : done) outcomes.push_back(std::move(*o));
  return outcomes;
}

}  // namespace

int runRegress(const std::vector<std::string>& rest) {
  const RegressArguments args = parseRegress(rest);
  std::vector<ReferenceCase> cases;
  for (ReferenceCase& c : findReferenceCases(args.referenceDir)) {
    bool selected = args.only.empty();
    for (const std::string& pattern : args.only)
      selected = selected || classSelected(c.className, pattern);
    if (selected) cases.push_back(std::move(c));
  }
  if (cases.empty()) {
    throw CommandError("no example to run: " + args.referenceDir +
                       " holds no folder with a comparisonSignals.txt" +
                       (args.only.empty() ? std::string() : " whose class --only selects"));
  }
  std::size_t width = 0;
  for (const ReferenceCase& c : cases) width = std::max(width, c.className.size());
  const auto print = [&](std::size_t index, const Outcome& o) {
    std::printf("%-8s %-*s %6.3f s (cpu %.3f s)%s%s\n", o.verdict.c_str(), static_cast<int>(width),
                cases[index].className.c_str(), o.seconds, o.cpuSeconds,
                o.detail.empty() ? "" : "  ", o.detail.c_str());
    std::fflush(stdout);
  };
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Outcome> outcomes = runAll(cases, args, print);
  const double total = secondsSince(t0);

  std::size_t match = 0, differs = 0, fails = 0, updated = 0, slowest = 0;
  std::vector<double> wall, cpu;
  double cpuTotal = 0;
  for (std::size_t k = 0; k < outcomes.size(); ++k) {
    const Outcome& o = outcomes[k];
    match += o.verdict == "match";
    differs += o.verdict == "differs";
    fails += o.verdict == "fails";
    updated += o.verdict == "updated";
    wall.push_back(o.seconds);
    cpu.push_back(o.cpuSeconds);
    cpuTotal += o.cpuSeconds;
    if (o.seconds > outcomes[slowest].seconds) slowest = k;
  }
  const std::string counts =
      args.update ? std::to_string(updated) + " updated, "
                  : std::to_string(match) + " match, " + std::to_string(differs) + " differ, ";
  std::printf(
      "%zu examples: %s%zu fail; %.3f s in all (-j %d), median %.3f s, slowest %.3f s (%s); "
      "cpu %.3f s in all, median %.3f s\n",
      outcomes.size(), counts.c_str(), fails, total, args.jobs, median(wall),
      outcomes[slowest].seconds, cases[slowest].className.c_str(), cpuTotal, median(cpu));
  return differs + fails > 0 ? kExitModelError : kExitOk;
}

}  // namespace pneumo::cli
