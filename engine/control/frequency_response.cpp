#include "engine/control/frequency_response.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace pneumo::control {

namespace {

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char text[160];
  std::snprintf(text, sizeof text, fmt, a, b, c, d);
  return text;
}

// An eigenvalue whose real part is this small against its size counts as on the axis.
bool onImaginaryAxis(std::complex<double> l) {
  return std::abs(l.real()) <= 1e-9 * std::max(1.0, std::abs(l));
}

}  // namespace

std::vector<BodePoint> frequencyResponse(const LinearModel& lin, int input, int output,
                                         double fromHz, double toHz, int points) {
  using Complex = std::complex<double>;
  const Eigen::Index n = lin.A.rows();
  const Eigen::MatrixXcd a = lin.A.cast<Complex>();
  const Eigen::VectorXcd b = lin.B.col(input).cast<Complex>();
  const Eigen::RowVectorXcd c = lin.C.row(output).cast<Complex>();
  const Complex d = lin.D(output, input);
  std::vector<BodePoint> out;
  double previous = 0.0;
  for (int k = 0; k < points; ++k) {
    const double fraction = points == 1 ? 0.0 : static_cast<double>(k) / (points - 1);
    const double hz = fromHz * std::pow(toHz / fromHz, fraction);
    const double w = 2.0 * std::numbers::pi * hz;
    Complex g = d;
    if (n > 0) {
      Eigen::MatrixXcd m = Complex(0.0, w) * Eigen::MatrixXcd::Identity(n, n) - a;
      g += (c * m.partialPivLu().solve(b))(0);
    }
    double phase = std::arg(g) * 180.0 / std::numbers::pi;
    if (k > 0) phase -= 360.0 * std::round((phase - previous) / 360.0);
    previous = phase;
    out.push_back({hz, 20.0 * std::log10(std::abs(g)), phase});
  }
  return out;
}

std::vector<std::complex<double>> eigenvalues(const Eigen::MatrixXd& a) {
  if (a.rows() == 0) return {};
  Eigen::EigenSolver<Eigen::MatrixXd> solver(a, false);
  std::vector<std::complex<double>> values(solver.eigenvalues().begin(),
                                           solver.eigenvalues().end());
  // Slowest first; a complex pair positive imaginary part first.
  std::sort(values.begin(), values.end(), [](std::complex<double> x, std::complex<double> y) {
    if (std::abs(x) != std::abs(y)) return std::abs(x) < std::abs(y);
    return x.imag() > y.imag();
  });
  return values;
}

std::pair<double, double> defaultFrequencyRange(const LinearModel& lin) {
  double slowest = 0.0, fastest = 0.0;
  for (std::complex<double> l : eigenvalues(lin.A)) {
    const double size = std::abs(l);
    if (size <= 1e-12) continue;
    slowest = slowest == 0.0 ? size : std::min(slowest, size);
    fastest = std::max(fastest, size);
  }
  if (fastest == 0.0) return {0.01, 100.0};
  const double toHz = 1.0 / (2.0 * std::numbers::pi);
  return {slowest * toHz / 10.0, fastest * toHz * 10.0};
}

std::vector<std::string> describeEigenvalues(const Eigen::MatrixXd& a) {
  std::vector<std::string> lines;
  double slowest = 0.0, fastest = 0.0;
  int onAxis = 0, unstable = 0;
  for (std::complex<double> l : eigenvalues(a)) {
    if (l.imag() < 0.0) continue;  // the conjugate of the one before
    std::string text =
        l.imag() > 0.0 ? format("%.6g +- %.6gi", l.real(), l.imag()) : format("%.6g", l.real());
    if (onImaginaryAxis(l)) {
      onAxis += l.imag() > 0.0 ? 2 : 1;
      text += l.imag() > 0.0 ? format("  (undamped, %.6g Hz)", l.imag() / (2.0 * std::numbers::pi))
                             : std::string("  (an integrator: no time constant)");
    } else {
      const double tau = 1.0 / std::abs(l.real());
      unstable += l.real() > 0.0 ? (l.imag() > 0.0 ? 2 : 1) : 0;
      text += format("  (time constant %.6g s", tau);
      if (l.imag() > 0.0) {
        text += format(", natural frequency %.6g Hz, damping %.4g",
                       std::abs(l) / (2.0 * std::numbers::pi), -l.real() / std::abs(l));
      }
      text += l.real() > 0.0 ? ", unstable)" : ")";
      slowest = std::max(slowest, tau);
      fastest = fastest == 0.0 ? tau : std::min(fastest, tau);
    }
    lines.push_back(text);
  }
  if (slowest > 0.0) {
    lines.push_back(format("slowest time constant %.6g s, fastest %.6g s", slowest, fastest));
  }
  if (onAxis > 0)
    lines.push_back(std::to_string(onAxis) +
                    " eigenvalue(s) on the imaginary axis (no time constant)");
  if (unstable > 0)
    lines.push_back(std::to_string(unstable) + " eigenvalue(s) in the right half plane: unstable");
  return lines;
}

}  // namespace pneumo::control
