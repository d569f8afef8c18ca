// `pneumo fit FILE.mo --data MEAS.csv --params a,b [--inputs-from IN.csv] [--weights y=1] -o
// FIT.json`.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "engine/cli/commands.h"
#include "pneumo/control.h"

namespace pneumo::cli {

namespace {

struct FitArguments {
  std::string file;
  ModelOptions load;
  std::vector<std::string> data, inputsFrom;
  FitOptions fit;
  std::string output;
  bool plot = true;
};

FitArguments parseFit(const std::vector<std::string>& rest) {
  FitArguments args;
  ArgumentReader reader(rest);
  while (reader.next()) {
    const std::string& a = reader.current();
    if (loadArgument(reader, args.load))
      continue;
    else if (a == "--data") {
      for (const std::string& f : listArgument(reader.value())) args.data.push_back(f);
    } else if (a == "--inputs-from") {
      for (const std::string& f : listArgument(reader.value())) args.inputsFrom.push_back(f);
    } else if (a == "--params") {
      for (const std::string& p : listArgument(reader.value())) args.fit.estimate.push_back(p);
    } else if (a == "--weights") {
      for (const std::string& kv : listArgument(reader.value())) {
        std::size_t eq = kv.find('=');
        if (eq == std::string::npos || eq == 0)
          throw UsageError("--weights needs NAME=WEIGHT,..., got '" + kv + "'");
        args.fit.weights[kv.substr(0, eq)] =
            numberArgument("--weights " + kv.substr(0, eq), kv.substr(eq + 1));
      }
    } else if (a == "--set")
      parameterArgument(reader.value(), args.fit.parameters);
    else if (a == "--rtol")
      args.fit.rtol = positiveArgument(a, reader.value(), 1.0);
    else if (a == "--substeps")
      args.fit.substeps =
          countArgument(a, reader.value(), 1, 100, "--substeps needs a whole number from 1 to 100");
    else if (a == "--max-iterations")
      args.fit.maxIterations = countArgument(
          a, reader.value(), 1, 10000, "--max-iterations needs a whole number from 1 to 10000");
    else if (a == "--method") {
      args.fit.method = reader.value();
      if (args.fit.method != "collocation" && args.fit.method != "shooting")
        throw UsageError("--method takes collocation or shooting, got '" + args.fit.method + "'");
    } else if (a == "--hessian") {
      args.fit.hessian = reader.value();
      if (args.fit.hessian != "gauss-newton" && args.fit.hessian != "exact" &&
          args.fit.hessian != "gauss-newton-only") {
        throw UsageError("--hessian takes gauss-newton, exact or gauss-newton-only, got '" +
                         args.fit.hessian + "'");
      }
    } else if (a == "--mesh")
      args.fit.meshPerSample =
          countArgument(a, reader.value(), 1, 100, "--mesh needs a whole number from 1 to 100");
    else if (a == "--order")
      args.fit.order =
          countArgument(a, reader.value(), 1, 5, "--order needs 1 to 5 Radau points per interval");
    else if (a == "--ipopt") {
      const std::string kv = reader.value();
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw UsageError("--ipopt needs NAME=VALUE, got '" + kv + "'");
      args.fit.ipopt.push_back({kv.substr(0, eq), kv.substr(eq + 1)});
    } else if (a == "--no-plot")
      args.plot = false;
    else if (a == "-o")
      args.output = reader.value();
    else
      reader.positional(args.file, "fit", "model file");
  }
  if (args.file.empty()) throw UsageError("missing model file");
  if (args.data.empty())
    throw UsageError("fit needs --data MEAS.csv (one or more files, one per experiment)");
  if (args.fit.estimate.empty())
    throw UsageError("fit needs --params a,b,... (the parameters to estimate)");
  if (args.output.empty()) throw UsageError("fit needs -o FIT.json");
  if (!args.inputsFrom.empty() && args.inputsFrom.size() != args.data.size()) {
    throw UsageError("--inputs-from needs one file per --data file (" +
                     std::to_string(args.data.size()) + ")");
  }
  return args;
}

double finiteOr(double v, double otherwise) { return std::isfinite(v) ? v : otherwise; }

std::string fitJson(const FitResult& r, const std::vector<std::string>& data) {
  using nlohmann::ordered_json;
  ordered_json j;
  ordered_json params = ordered_json::object();
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    ordered_json p = {{"value", r.value[k]}, {"stderr", r.stderrs[k]}, {"initial", r.initial[k]}};
    if (k < r.collocationStderrs.size()) p["stderr_collocation"] = r.collocationStderrs[k];
    if (std::isfinite(r.bounds[k].first)) p["min"] = r.bounds[k].first;
    if (std::isfinite(r.bounds[k].second)) p["max"] = r.bounds[k].second;
    params[r.names[k]] = p;
  }
  j["method"] = r.method;
  j["parameters"] = params;
  ordered_json correlation = ordered_json::array();
  for (int a = 0; a < r.correlation.rows; ++a) {
    ordered_json row = ordered_json::array();
    for (int b = 0; b < r.correlation.cols; ++b) row.push_back(finiteOr(r.correlation(a, b), 0.0));
    correlation.push_back(row);
  }
  j["correlation"] = correlation;
  ordered_json rms = ordered_json::object();
  for (const auto& [name, value] : r.rms) rms[name] = value;
  j["residual_rms"] = rms;
  ordered_json experiments = ordered_json::array();
  for (const std::string& file : data) {
    ordered_json e = {{"data", file}};
    ordered_json perVariable = ordered_json::object();
    for (const FitSeries& s : r.series) {
      if (s.experiment == file) perVariable[s.variable] = s.rms;
    }
    e["residual_rms"] = perVariable;
    experiments.push_back(e);
  }
  j["experiments"] = experiments;
  j["cost"] = r.cost;
  j["points"] = r.points;
  j["degrees_of_freedom"] = r.points - static_cast<int>(r.names.size());
  j["iterations"] = r.iterations;
  j["converged"] = r.converged;
  if (r.method == "collocation") {
    j["ipopt_status"] = r.status;
    j["nlp"] = {{"variables", r.nlpVariables}, {"constraints", r.nlpConstraints}};
    j["notes"] = r.notes;
  }
  j["seconds"] = r.seconds;
  return j.dump(2) + "\n";
}

std::string stem(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  return dot != std::string::npos && (slash == std::string::npos || dot > slash)
             ? path.substr(0, dot)
             : path;
}

// One panel per measured series (at most 8): the data as points, the fit as a line.
bool plotFit(const FitResult& r, const std::string& png) {
  const std::size_t panels = std::min<std::size_t>(r.series.size(), 8);
  std::vector<std::string> files;
  for (std::size_t k = 0; k < panels; ++k) {
    files.push_back(png + "." + std::to_string(k) + ".dat");
    std::FILE* f = std::fopen(files.back().c_str(), "w");
    if (!f) return false;
    const FitSeries& s = r.series[k];
    for (std::size_t i = 0; i < s.time.size(); ++i)
      std::fprintf(f, "%.10g %.10g %.10g\n", s.time[i], s.measured[i], s.fitted[i]);
    std::fclose(f);
  }
  const std::string script = png + ".gp";
  std::FILE* f = std::fopen(script.c_str(), "w");
  if (!f) return false;
  std::fprintf(f,
               "set terminal pngcairo size 900,%zu noenhanced\nset output '%s'\nset multiplot "
               "layout %zu,1\nset grid\n",
               300 * panels, png.c_str(), panels);
  for (std::size_t k = 0; k < panels; ++k) {
    const FitSeries& s = r.series[k];
    std::fprintf(f, "set title '%s (%s): RMS residual %g'\nset xlabel 'time (s)'\n",
                 s.variable.c_str(), s.experiment.c_str(), s.rms);
    std::fprintf(f,
                 "plot '%s' using 1:2 with points pt 7 ps 0.6 title 'measured', '' using 1:3 with "
                 "lines lw 2 title 'fitted'\n",
                 files[k].c_str());
  }
  std::fprintf(f, "unset multiplot\n");
  std::fclose(f);
  const int status = std::system(("gnuplot '" + script + "' 2>/dev/null").c_str());
  std::remove(script.c_str());
  for (const std::string& file : files) std::remove(file.c_str());
  return status == 0;
}

}  // namespace

int runFit(const std::vector<std::string>& rest) {
  FitArguments args = parseFit(rest);
  FlatModel model = FlatModel::fromFile(args.file, args.load);
  std::vector<FitExperiment> experiments;
  for (std::size_t k = 0; k < args.data.size(); ++k) {
    FitExperiment e{args.data[k]};
    if (!args.inputsFrom.empty()) e.inputs.push_back(args.inputsFrom[k]);
    experiments.push_back(std::move(e));
  }
  FitResult r = fitParameters(model, experiments, args.fit);
  writeFileAtomically(args.output, fitJson(r, args.data));
  std::printf(
      "fit (%s): %s, %zu experiment%s, %d measured values, %zu parameters: %s after %d "
      "iterations, %.3g s\n",
      r.method.c_str(), model.name().c_str(), experiments.size(),
      experiments.size() == 1 ? "" : "s", r.points, r.names.size(),
      r.converged ? "converged" : "NOT converged", r.iterations, r.seconds);
  if (r.method == "collocation") {
    std::printf("  NLP: %d variables, %d constraints; Ipopt: %s\n", r.nlpVariables,
                r.nlpConstraints, r.status.c_str());
    for (const std::string& note : r.notes) std::printf("  note: %s\n", note.c_str());
  }
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    std::printf("  %s = %.8g +- %.3g (start %.6g)\n", r.names[k].c_str(), r.value[k], r.stderrs[k],
                r.initial[k]);
  }
  if (r.names.size() > 1) {
    std::printf("  correlation:\n");
    for (int a = 0; a < r.correlation.rows; ++a) {
      std::printf("   ");
      for (int b = 0; b < r.correlation.cols; ++b) std::printf(" %7.4f", r.correlation(a, b));
      std::printf("\n");
    }
  }
  for (const auto& [name, value] : r.rms)
    std::printf("  residual RMS %s: %.6g\n", name.c_str(), value);
  std::printf("  written: %s\n", args.output.c_str());
  if (args.plot) {
    const std::string png = stem(args.output) + ".png";
    if (plotFit(r, png)) {
      std::printf("  plot: %s\n", png.c_str());
    } else {
      std::fprintf(stderr,
                   "pneumo: warning: gnuplot failed or is missing (tools/install-deps installs "
                   "gnuplot-nox); no plot\n");
    }
  }
  return r.converged ? 0 : 1;
}

}  // namespace pneumo::cli
