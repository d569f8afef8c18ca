// The real-time loop: a periodic task on absolute deadlines
// (clock_nanosleep on CLOCK_MONOTONIC with TIMER_ABSTIME), counting overruns,
// with optional SCHED_FIFO priority and locked memory (Linux).
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_REALTIME_H_
#define PNEUMO_RUNTIME_REALTIME_H_

#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cstdint>

namespace pneumo::rt {

struct LoopOptions {
  std::int64_t periodNs = 1000000;
  // Periods to run (0: until the task asks to stop).
  std::int64_t cycles = 0;
  // SCHED_FIFO priority (0: leave the scheduling policy alone).
  int fifoPriority = 0;
  // mlockall(MCL_CURRENT | MCL_FUTURE) before the first period.
  bool lockMemory = false;
};

struct LoopStats {
  std::int64_t cycles = 0;
  // Periods whose task finished after the next deadline.
  std::int64_t overruns = 0;
  // Largest lateness of a wake-up and longest task, in nanoseconds.
  std::int64_t maxLatencyNs = 0;
  std::int64_t maxTaskNs = 0;
  // What setting the priority and locking memory gave (0 or errno-like codes).
  int fifoResult = 0, lockResult = 0;
};

inline std::int64_t toNs(const timespec& t) {
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec;
}
inline timespec fromNs(std::int64_t ns) {
  timespec t;
  t.tv_sec = static_cast<time_t>(ns / 1000000000);
  t.tv_nsec = static_cast<long>(ns % 1000000000);
  return t;
}
inline std::int64_t nowNs() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return toNs(t);
}

// Runs task(cycle, overrun) once per period; task returns false to stop.
// overrun tells the task the previous period missed its deadline, so the
// safety supervisor can react. Deadlines are absolute: a late period does
// not shift the ones after it (missed periods are skipped, and counted).
template <class Task>
LoopStats runPeriodic(const LoopOptions& options, Task&& task) {
  LoopStats stats;
  if (options.lockMemory) stats.lockResult = mlockall(MCL_CURRENT | MCL_FUTURE);
  if (options.fifoPriority > 0) {
    sched_param sp{};
    sp.sched_priority = options.fifoPriority;
    stats.fifoResult = sched_setscheduler(0, SCHED_FIFO, &sp);
  }
  std::int64_t next = nowNs() + options.periodNs;
  bool overrun = false;
  for (std::int64_t cycle = 0; options.cycles == 0 || cycle < options.cycles; ++cycle) {
    // Sleep until the absolute deadline (retried when a signal interrupts it).
    const timespec deadline = fromNs(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) != 0) {
    }
    const std::int64_t woke = nowNs();
    if (woke - next > stats.maxLatencyNs) stats.maxLatencyNs = woke - next;
    const bool more = task(cycle, overrun);
    const std::int64_t done = nowNs();
    if (done - woke > stats.maxTaskNs) stats.maxTaskNs = done - woke;
    ++stats.cycles;
    next += options.periodNs;
    overrun = done > next;
    if (overrun) {
      ++stats.overruns;
      // Skip the periods already missed, keeping the phase.
      const std::int64_t missed = (done - next) / options.periodNs + 1;
      next += missed * options.periodNs;
    }
    if (!more) break;
  }
  return stats;
}

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_REALTIME_H_
