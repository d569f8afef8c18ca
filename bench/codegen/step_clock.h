// Step timing shared by the codegen benchmark programs (bench/cases/codegen-step): every period timed
// on its own with steady_clock (median and maximum; the timer's overhead is in each figure), then
// further periods in blocks of kBlock (the median block's time per period: the timer's overhead
// spread over the block, the figure the ratios use).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

namespace pneumo::bench {

struct StepTimes {
  long medianNs = 0, maxNs = 0;
  double blockNs = 0.0;
};

inline constexpr long kBlock = 100;

// period(n) runs period n (1, 2, ...): steps periods timed one by one, then up to
// blockSteps more in blocks.
template <class Period>
StepTimes timeSteps(long steps, long blockSteps, Period&& period) {
  using Clock = std::chrono::steady_clock;
  StepTimes times;
  std::vector<long> ns(static_cast<std::size_t>(steps > 0 ? steps : 1), 0);
  for (long n = 1; n <= steps; ++n) {
    const auto start = Clock::now();
    period(n);
    const auto stop = Clock::now();
    ns[static_cast<std::size_t>(n - 1)] =
        std::chrono::duration_cast<std::chrono::nanoseconds>(stop - start).count();
  }
  times.maxNs = *std::max_element(ns.begin(), ns.end());
  std::nth_element(ns.begin(), ns.begin() + steps / 2, ns.end());
  times.medianNs = ns[static_cast<std::size_t>(steps / 2)];
  std::vector<double> blocks;
  for (long b = 0; (b + 1) * kBlock <= blockSteps; ++b) {
    const auto start = Clock::now();
    for (long k = 1; k <= kBlock; ++k) period(steps + b * kBlock + k);
    const auto stop = Clock::now();
    blocks.push_back(
        static_cast<double>(
            std::chrono::duration_cast<std::chrono::nanoseconds>(stop - start).count()) /
        static_cast<double>(kBlock));
  }
  if (!blocks.empty()) {
    std::nth_element(blocks.begin(), blocks.begin() + static_cast<long>(blocks.size() / 2),
                     blocks.end());
    times.blockNs = blocks[blocks.size() / 2];
  }
  return times;
}

// The line every program prints.
inline void printTimes(const StepTimes& t, long steps, double checksum, long unconverged) {
  std::printf("median_ns=%ld max_ns=%ld block_ns=%.1f steps=%ld checksum=%.17g unconverged=%ld\n",
              t.medianNs, t.maxNs, t.blockNs, steps, checksum, unconverged);
}

}  // namespace pneumo::bench
