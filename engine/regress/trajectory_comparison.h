// The criterion a simulated trajectory is held to against reference results: at every reference
// point (t, r) of a signal, some value of the simulated trajectory within t +- a window (a
// fraction of the reference's time span) must lie within a tolerance (a fraction of the
// signal's size) of r, at a required share of the points.
//
// "Some value within the window" is taken over the simulated trajectory as a path: linear
// between its rows, and vertical at an event, where it has two rows at one time (the left and
// the right limit). The values such a path takes over [t - w, t + w] are the interval from the
// smallest to the largest of its rows inside the window and its interpolated values at the
// window's ends, so a reference value counts as matched when it lies within the tolerance of
// that interval. A jump a little earlier or later than the reference's is matched; a value
// that is wrong everywhere in the window is not.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace pneumo::regress {

// A table of signals over time: time non-decreasing (two equal times at an event), one column
// per name with one value per time.
struct Trajectory {
  std::vector<double> time;
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;

  // The index of a column, or -1.
  int find(const std::string& name) const;
};

struct Criterion {
  // The window around each reference point: +- this fraction of the reference's time span.
  double timeWindow = 1e-3;
  // The tolerance: this fraction of max(range of the reference signal, magnitudeShare times
  // its largest magnitude), and at least absoluteFloor (for a signal that is zero throughout).
  double valueFraction = 2e-3;
  double magnitudeShare = 0.1;
  double absoluteFloor = 1e-10;
  // A signal matches when at least this share of its reference points is matched.
  double requiredShare = 0.99;
};

// One signal against its reference.
struct SignalComparison {
  std::string name;
  std::size_t points = 0;   // reference points
  std::size_t matched = 0;  // of them, matched
  double tolerance = 0;     // the value tolerance
  // The point farthest from the simulated values in its window: its time, the reference value
  // there, the closest simulated value in the window and by how much it misses the tolerance
  // band (0 when every point is matched).
  double worstTime = 0, worstReference = 0, worstValue = 0, worstExcess = 0;

  double share() const { return points ? static_cast<double>(matched) / points : 1.0; }
};

struct Comparison {
  std::vector<SignalComparison> signals;  // in the reference's column order
  // The signals below the required share; and the signal to report (the lowest share, then
  // the largest excess relative to its tolerance), -1 when there are no signals.
  std::vector<std::size_t> differing;
  int worst = -1;
  double window = 0;  // the half-width of the time window used, in seconds

  bool matches() const { return differing.empty(); }
};

// Compares every column of reference with the column of the same name in result (which must
// have them all: the caller checks). result's rows must be in time order.
Comparison compareTrajectories(const Trajectory& result, const Trajectory& reference,
                               const Criterion& criterion = {});

}  // namespace pneumo::regress
