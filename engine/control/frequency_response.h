// The frequency response G(j w) = C (j w I - A)^-1 B + D of one input-output pair of a
// linear model, and the eigenvalues of A with their time constants.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "engine/control/linearize.h"

namespace pneumo::control {

struct BodePoint {
  double hz = 0.0;
  double magnitudeDb = 0.0;
  // Unwrapped: consecutive points differ by less than 180 degrees, the first in (-180, 180].
  double phaseDeg = 0.0;
};

// points frequencies spaced logarithmically from fromHz to toHz (both included).
std::vector<BodePoint> frequencyResponse(const LinearModel& lin, int input, int output,
                                         double fromHz, double toHz, int points);
// A decade below the slowest and above the fastest non-zero eigenvalue (0.01 to 100 Hz when
// A has none), in Hz.
std::pair<double, double> defaultFrequencyRange(const LinearModel& lin);

std::vector<std::complex<double>> eigenvalues(const Eigen::MatrixXd& a);

// Lines for the eigenvalues of A: each eigenvalue (a complex pair once) with its time
// constant, natural frequency and damping, then the slowest and fastest time constants.
std::vector<std::string> describeEigenvalues(const Eigen::MatrixXd& a);

}  // namespace pneumo::control
