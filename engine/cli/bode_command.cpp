// `pneumo bode LIN.json --input u --output y [--from F1 --to F2] -o BODE.csv` (and BODE.png).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>

#include "engine/cli/commands.h"
#include "pneumo/control.h"

namespace pneumo::cli {

namespace {

struct BodeArguments {
  std::string file, input, output, csv;
  std::optional<double> from, to;
  int points = 400;
  bool plot = true;
};

BodeArguments parseBode(const std::vector<std::string>& rest) {
  BodeArguments args;
  ArgumentReader reader(rest);
  while (reader.next()) {
    const std::string& a = reader.current();
    if (a == "--input")
      args.input = reader.value();
    else if (a == "--output")
      args.output = reader.value();
    else if (a == "--from")
      args.from = numberArgument(a, reader.value());
    else if (a == "--to")
      args.to = numberArgument(a, reader.value());
    else if (a == "--points")
      args.points = countArgument(a, reader.value(), 2, 1000000,
                                  "--points needs a whole number from 2 to 1000000");
    else if (a == "--no-plot")
      args.plot = false;
    else if (a == "-o")
      args.csv = reader.value();
    else
      reader.positional(args.file, "bode", "linear model");
  }
  if (args.file.empty()) throw UsageError("missing linear model (LIN.json, from pneumo linearize)");
  if (args.csv.empty()) throw UsageError("bode needs -o BODE.csv");
  if (args.from && !(*args.from > 0.0)) throw UsageError("--from needs a positive frequency in Hz");
  if (args.to && !(*args.to > 0.0)) throw UsageError("--to needs a positive frequency in Hz");
  return args;
}

// The index of name in names; with no name given, the only entry.
int pick(const std::vector<std::string>& names, const std::string& name, const char* what,
         const std::string& file) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  if (name.empty()) {
    if (names.size() == 1) return 0;
    throw UsageError(std::string("name the ") + what + " with --" + what + " (" + file + " has " +
                     (names.empty() ? std::string("none") : list) + ")");
  }
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return static_cast<int>(k);
  }
  throw CommandError(file + ": no " + what + " '" + name + "' (its " + what +
                     "s: " + (names.empty() ? std::string("none") : list) + ")");
}

std::string stem(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  return dot != std::string::npos && (slash == std::string::npos || dot > slash)
             ? path.substr(0, dot)
             : path;
}

// Magnitude above phase against a logarithmic frequency axis; false when gnuplot fails.
bool plotBode(const std::string& csv, const std::string& png, const std::string& title) {
  const std::string script = png + ".gp";
  {
    std::FILE* f = std::fopen(script.c_str(), "w");
    if (!f) return false;
    std::fprintf(f,
                 "set terminal pngcairo size 900,700 noenhanced\n"
                 "set output '%s'\n"
                 "set datafile separator ','\n"
                 "set multiplot layout 2,1 title '%s'\n"
                 "set logscale x\nset grid xtics mxtics ytics\n"
                 "set ylabel 'magnitude (dB)'\nunset key\n"
                 "plot '%s' using 1:2 skip 1 with lines lw 2\n"
                 "set xlabel 'frequency (Hz)'\nset ylabel 'phase (deg)'\n"
                 "plot '%s' using 1:3 skip 1 with lines lw 2\n"
                 "unset multiplot\n",
                 png.c_str(), title.c_str(), csv.c_str(), csv.c_str());
    std::fclose(f);
  }
  const int status = std::system(("gnuplot '" + script + "' 2>/dev/null").c_str());
  std::remove(script.c_str());
  return status == 0;
}

}  // namespace

int runBode(const std::vector<std::string>& rest) {
  BodeArguments args = parseBode(rest);
  LinearModel lin = readLinearModel(args.file);
  const int input = pick(lin.inputs, args.input, "input", args.file);
  const int output = pick(lin.outputs, args.output, "output", args.file);
  auto [from, to] = defaultFrequencyRange(lin);
  if (args.from) from = *args.from;
  if (args.to) to = *args.to;
  if (!(to > from)) throw UsageError("--to must be above --from");
  std::vector<BodePoint> points = frequencyResponse(lin, input, output, from, to, args.points);
  // No path from the input to the output (a dead band at the point, or a decoupled pair).
  if (std::all_of(points.begin(), points.end(),
                  [](const BodePoint& p) { return std::isinf(p.magnitudeDb); })) {
    throw CommandError(
        args.file + ": the response from " + lin.inputs[input] + " to " + lin.outputs[output] +
        " is zero at every frequency (B, C and D leave no path between them at the operating "
        "point); nothing written");
  }
  std::ostringstream csv;
  csv << "frequency_Hz,magnitude_dB,phase_deg\n";
  char line[96];
  for (const BodePoint& p : points) {
    std::snprintf(line, sizeof line, "%.10g,%.10g,%.10g\n", p.hz, p.magnitudeDb, p.phaseDeg);
    csv << line;
  }
  writeFileAtomically(args.csv, csv.str());
  std::printf("bode: %s, from %s to %s: %zu frequencies, %g to %g Hz -> %s\n", lin.model.c_str(),
              lin.inputs[input].c_str(), lin.outputs[output].c_str(), points.size(), from, to,
              args.csv.c_str());
  std::printf("  at %g Hz: %.4g dB, %.4g deg; at %g Hz: %.4g dB, %.4g deg\n", points.front().hz,
              points.front().magnitudeDb, points.front().phaseDeg, points.back().hz,
              points.back().magnitudeDb, points.back().phaseDeg);
  if (args.plot) {
    const std::string png = stem(args.csv) + ".png";
    if (plotBode(args.csv, png,
                 lin.model + ": " + lin.inputs[input] + " -> " + lin.outputs[output])) {
      std::printf("  plot: %s\n", png.c_str());
    } else {
      std::fprintf(stderr,
                   "pneumo: warning: gnuplot failed or is missing (tools/install-deps installs "
                   "gnuplot-nox); no plot\n");
    }
  }
  return 0;
}

}  // namespace pneumo::cli
