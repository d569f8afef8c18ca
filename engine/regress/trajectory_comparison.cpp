#include "engine/regress/trajectory_comparison.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace pneumo::regress {

int Trajectory::find(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return static_cast<int>(k);
  }
  return -1;
}

namespace {

// The smallest and largest value the simulated path takes over [a, b] (see the header):
// its rows inside and its interpolated values at both ends. Times outside the run are
// clipped to its first and last row.
struct Band {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool invalid = false;  // a NaN in the window
  void add(double v) {
    if (std::isnan(v)) invalid = true;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

// The path's value at t: linear between the rows around t; at a row's time, every row there.
void addValueAt(const std::vector<double>& time, const std::vector<double>& y, double t,
                Band& band) {
  const std::size_t n = time.size();
  auto first = std::lower_bound(time.begin(), time.end(), t);
  const std::size_t i = static_cast<std::size_t>(first - time.begin());
  if (i == 0) {
    band.add(y.front());
  } else if (i == n) {
    band.add(y.back());
  } else if (time[i] == t) {
    for (std::size_t k = i; k < n && time[k] == t; ++k) band.add(y[k]);
  } else {
    const double s = (t - time[i - 1]) / (time[i] - time[i - 1]);
    band.add(y[i - 1] + s * (y[i] - y[i - 1]));
  }
}

Band bandOver(const std::vector<double>& time, const std::vector<double>& y, double a, double b) {
  Band band;
  addValueAt(time, y, a, band);
  addValueAt(time, y, b, band);
  auto from = std::lower_bound(time.begin(), time.end(), a);
  auto to = std::upper_bound(time.begin(), time.end(), b);
  for (auto it = from; it < to; ++it) band.add(y[static_cast<std::size_t>(it - time.begin())]);
  return band;
}

SignalComparison compareSignal(const std::vector<double>& time, const std::vector<double>& y,
                               const std::vector<double>& refTime, const std::vector<double>& ref,
                               double window, const Criterion& criterion) {
  SignalComparison c;
  c.points = ref.size();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, magnitude = 0;
  for (double r : ref) {
    lo = std::min(lo, r);
    hi = std::max(hi, r);
    magnitude = std::max(magnitude, std::abs(r));
  }
  const double size = ref.empty() ? 0.0 : std::max(hi - lo, criterion.magnitudeShare * magnitude);
  c.tolerance = std::max(criterion.valueFraction * size, criterion.absoluteFloor);
  double worstRatio = -1;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const Band band = bandOver(time, y, refTime[k] - window, refTime[k] + window);
    const double r = ref[k];
    double excess, closest;
    if (band.invalid || std::isnan(r)) {
      excess = std::numeric_limits<double>::infinity();
      closest = std::numeric_limits<double>::quiet_NaN();
    } else {
      closest = std::clamp(r, band.lo, band.hi);
      excess = std::max(0.0, std::abs(r - closest) - c.tolerance);
    }
    if (excess == 0.0) ++c.matched;
    const double ratio = excess / c.tolerance;
    if (ratio > worstRatio) {
      worstRatio = ratio;
      c.worstTime = refTime[k];
      c.worstReference = r;
      c.worstValue = closest;
      c.worstExcess = excess;
    }
  }
  return c;
}

}  // namespace

Comparison compareTrajectories(const Trajectory& result, const Trajectory& reference,
                               const Criterion& criterion) {
  Comparison out;
  if (result.time.empty()) throw std::invalid_argument("compareTrajectories: no simulated rows");
  const double span = reference.time.empty() ? 0.0 : reference.time.back() - reference.time.front();
  out.window = criterion.timeWindow * span;
  for (std::size_t s = 0; s < reference.names.size(); ++s) {
    const int k = result.find(reference.names[s]);
    if (k < 0) {
      throw std::invalid_argument("compareTrajectories: the result has no column " +
                                  reference.names[s]);
    }
    SignalComparison c = compareSignal(result.time, result.columns[static_cast<std::size_t>(k)],
                                       reference.time, reference.columns[s], out.window, criterion);
    c.name = reference.names[s];
    if (c.share() < criterion.requiredShare) out.differing.push_back(s);
    out.signals.push_back(std::move(c));
  }
  // The signal to report: the lowest share matched, then the largest relative miss.
  for (std::size_t s = 0; s < out.signals.size(); ++s) {
    if (out.worst < 0) {
      out.worst = static_cast<int>(s);
      continue;
    }
    const SignalComparison& a = out.signals[s];
    const SignalComparison& b = out.signals[static_cast<std::size_t>(out.worst)];
    if (a.share() < b.share() ||
        (a.share() == b.share() && a.worstExcess / a.tolerance > b.worstExcess / b.tolerance))
      out.worst = static_cast<int>(s);
  }
  return out;
}

}  // namespace pneumo::regress
