// The seed paper's experiments in simulation: Table 3 (four controllers, 0.25 Hz sine,
// no load), Table 4 (EPSMC with 1-4 kg), the 0.4 and 0.8 Hz runs and gait tracking.
// Each controller is tuned once on the no-load 0.25 Hz case by Nelder-Mead over the
// logarithms of its gains with the same budget, then frozen. Writes OUTDIR/results.csv,
// OUTDIR/report.md, OUTDIR/tuning.csv and one trace CSV per run for the plots.
//
// usage: paper_experiments OUTDIR [--quick] [--models DIR]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <atomic>
#include <future>
#include <mutex>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "engine/api/pipeline.h"
#include "engine/sim/simulate.h"
#include "engine/structure/compiled_model.h"

namespace {

namespace fs = std::filesystem;
using pneumo::sim::SimulationOptions;

// A closed-loop rig model and the gains tuning may change.
struct Controller {
  std::string name;
  std::string file;
  std::vector<std::string> gains;
};

// What one run measures, from the sampled desired and actual angles (seed eq. 34).
struct Metrics {
  double maxError = 0.0, meanError = 0.0;
};

// Keeps time, desired and actual angle (deg) of every row after the settling time.
class TraceSink : public pneumo::sim::RowSink {
 public:
  explicit TraceSink(double skip) : skip_(skip) {}
  void header(const std::vector<std::string>& names) override {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == "theta_d_deg") desired_ = static_cast<int>(i);
      if (names[i] == "theta_deg") actual_ = static_cast<int>(i);
    }
    if (desired_ < 0 || actual_ < 0) throw std::runtime_error("the model has no theta_deg / theta_d_deg outputs");
  }
  void row(double t, const std::vector<double>& v) override {
    if (!times.empty() && t == times.back()) return;  // one row per instant (right limits dropped)
    times.push_back(t);
    desired.push_back(v[desired_]);
    actual.push_back(v[actual_]);
  }
  Metrics metrics() const {
    Metrics m;
    std::size_t n = 0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      if (times[i] < skip_) continue;
      double e = std::abs(desired[i] - actual[i]);
      m.maxError = std::max(m.maxError, e);
      m.meanError += e;
      ++n;
    }
    if (n > 0) m.meanError /= static_cast<double>(n);
    return m;
  }
  std::vector<double> times, desired, actual;

 private:
  double skip_;
  int desired_ = -1, actual_ = -1;
};

struct Case {
  std::string experiment;
  double loadKg = 0.0;
  double freqHz = 0.25;
  bool gait = false;
};

class Experiments {
 public:
  Experiments(std::string modelsDir, std::string outDir, bool quick)
      : modelsDir_(std::move(modelsDir)), outDir_(std::move(outDir)), quick_(quick) {}

  int run() {
    fs::create_directories(outDir_);
    auto begin = std::chrono::steady_clock::now();
    std::vector<Controller> controllers = {
        {"EPSMC", "KneeRigEPSMC.mo", {"ctrl.Kp", "ctrl.H", "ctrl.I", "ctrl.Gamma"}},
        {"PSMC", "KneeRigPSMC.mo", {"ctrl.K", "ctrl.B", "ctrl.L", "ctrl.H"}},
        {"PID", "KneeRigPID.mo", {"ctrl.kp", "ctrl.ki", "ctrl.kd"}},
        {"FUZZY", "KneeRigFUZZY.mo", {"ctrl.ke", "ctrl.kde", "ctrl.ku"}},
    };
    std::ofstream results(outDir_ + "/results.csv");
    results << "experiment,controller,load_kg,freq_hz,max_error_deg,mean_error_deg\n";
    std::ofstream tuning(outDir_ + "/tuning.csv");
    tuning << "controller,gain,value,evaluations,cost_deg\n";
    // Controllers are independent: run two at a time (the machine has two cores).
    std::vector<std::future<std::string>> jobs;
    std::vector<std::string> rows(controllers.size()), tunings(controllers.size());
    for (std::size_t i = 0; i < controllers.size(); ++i) {
      jobs.push_back(std::async(std::launch::async, [this, &controllers, &tunings, i] {
        return runController(controllers[i], tunings[i]);
      }));
      if (jobs.size() == 2 || i + 1 == controllers.size()) {
        for (auto& j : jobs) j.wait();
        jobs.clear();
      }
    }
    for (std::size_t i = 0; i < controllers.size(); ++i) {
      results << results_[controllers[i].name];
      tuning << tunings[i];
    }
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    long sims = simulations_.load();
    std::printf("all runs: %.1f s (%ld closed-loop simulations on 2 threads)\n", seconds, sims);
    std::ofstream timing(outDir_ + "/timing.txt");
    timing << "total_s=" << seconds << " simulations=" << sims << " run_length_s=" << stopTime() << "\n";
    return 0;
  }

 private:
  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
  double stopTime() const { return quick_ ? 4.0 : 12.0; }

  // Tune one controller, then run its cases; returns nothing but fills results_.
  std::string runController(const Controller& c, std::string& tuningOut) {
    pneumo::lang::SourceManager sources;
    pneumo::structure::CompiledModel model =
        pneumo::structure::compileStructure(pneumo::flattenFile(sources, modelsDir_ + "/" + c.file, {}));
    std::ostringstream tuning;
    std::vector<double> gains = tune(model, c, tuning);
    tuningOut = tuning.str();
    std::vector<Case> cases = {{"table3", 0, 0.25, false}, {"frequency", 0, 0.4, false},
                               {"frequency", 0, 0.8, false}, {"gait", 0, 0, true}};
    if (c.name == "EPSMC") {
      for (double kg : {1.0, 2.0, 3.0, 4.0}) cases.push_back({"table4", kg, 0.25, false});
    }
    std::ostringstream rows;
    for (const Case& k : cases) {
      TraceSink trace = simulate(model, c, gains, k, true);
      Metrics m = trace.metrics();
      rows << k.experiment << "," << c.name << "," << k.loadKg << "," << (k.gait ? 0.0 : k.freqHz) << ","
           << m.maxError << "," << m.meanError << "\n";
      std::string id = k.experiment + "_" + c.name + "_" + fmt(k.loadKg) + "kg_" + (k.gait ? "gait" : fmt(k.freqHz) + "Hz");
      writeTrace(outDir_ + "/trace_" + id + ".csv", trace);
      std::lock_guard<std::mutex> lock(printMutex_);
      std::printf("%-9s %-6s load %.0f kg %-7s MaxError %6.2f deg  mean %6.2f deg\n", k.experiment.c_str(),
                  c.name.c_str(), k.loadKg, k.gait ? "gait" : (fmt(k.freqHz) + " Hz").c_str(), m.maxError, m.meanError);
      std::fflush(stdout);
    }
    std::lock_guard<std::mutex> lock(printMutex_);
    results_[c.name] = rows.str();
    return c.name;
  }

  // Simulate one case; the error is measured after the first second (the start-up transient).
  TraceSink simulate(const pneumo::structure::CompiledModel& model, const Controller& c, const std::vector<double>& gains,
                     const Case& k, bool fullLength) {
    SimulationOptions o;
    o.stop = fullLength ? stopTime() : (quick_ ? 3.0 : 6.0);
    o.interval = 1e-3;
    o.rtol = 1e-5;
    o.vars = {"theta_deg", "theta_d_deg"};
    for (std::size_t i = 0; i < gains.size(); ++i) o.overrides.push_back({c.gains[i], gains[i]});
    o.overrides.push_back({"load_mass", k.loadKg});
    o.overrides.push_back({"ref_freq", k.gait ? 0.5 : k.freqHz});
    o.overrides.push_back({"ref_gait", k.gait ? 1.0 : 0.0});
    TraceSink trace(1.0);
    ++simulations_;
    try {
      pneumo::sim::simulate(model, o, trace);
    } catch (const std::exception& e) {
      // A gain set that makes the loop fail counts as infinitely bad during tuning.
      if (fullLength) throw;
      trace.times.clear();
    }
    return trace;
  }

  // Nelder-Mead over log(gains) with a fixed budget of simulations, the same for every controller.
  std::vector<double> tune(const pneumo::structure::CompiledModel& model, const Controller& c, std::ostream& log) {
    std::vector<double> start = nominalGains(model, c);
    std::size_t n = start.size();
    const int budget = quick_ ? 6 : 16;
    int evaluations = 0;
    auto cost = [&](const std::vector<double>& logGains) {
      std::vector<double> g(n);
      for (std::size_t i = 0; i < n; ++i) g[i] = std::exp(logGains[i]);
      ++evaluations;
      TraceSink trace = simulate(model, c, g, {"table3", 0, 0.25, false}, false);
      if (trace.times.empty()) return 1e9;
      Metrics m = trace.metrics();
      return m.meanError + 0.1 * m.maxError;
    };
    std::vector<std::vector<double>> simplex(n + 1, std::vector<double>(n));
    for (std::size_t i = 0; i < n; ++i) simplex[0][i] = std::log(start[i]);
    for (std::size_t j = 1; j <= n; ++j) {
      simplex[j] = simplex[0];
      simplex[j][j - 1] += 0.5;
    }
    std::vector<double> f(n + 1);
    for (std::size_t j = 0; j <= n; ++j) f[j] = cost(simplex[j]);
    while (evaluations < budget) {
      // Order, then reflect, expand, contract or shrink.
      std::vector<std::size_t> order(n + 1);
      for (std::size_t j = 0; j <= n; ++j) order[j] = j;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return f[a] < f[b]; });
      std::vector<std::vector<double>> s2;
      std::vector<double> f2;
      for (std::size_t j : order) s2.push_back(simplex[j]), f2.push_back(f[j]);
      simplex = s2;
      f = f2;
      std::vector<double> centroid(n, 0.0);
      for (std::size_t j = 0; j < n; ++j) {
        for (std::size_t i = 0; i < n; ++i) centroid[i] += simplex[j][i] / static_cast<double>(n);
      }
      auto along = [&](double t) {
        std::vector<double> p(n);
        for (std::size_t i = 0; i < n; ++i) p[i] = centroid[i] + t * (simplex[n][i] - centroid[i]);
        return p;
      };
      std::vector<double> r = along(-1.0);
      double fr = cost(r);
      if (fr < f[0]) {
        std::vector<double> e = along(-2.0);
        double fe = cost(e);
        if (fe < fr) simplex[n] = e, f[n] = fe;
        else simplex[n] = r, f[n] = fr;
      } else if (fr < f[n - 1]) {
        simplex[n] = r;
        f[n] = fr;
      } else {
        std::vector<double> k = along(0.5);
        double fk = cost(k);
        if (fk < f[n]) {
          simplex[n] = k;
          f[n] = fk;
        } else {
          for (std::size_t j = 1; j <= n; ++j) {
            for (std::size_t i = 0; i < n; ++i) simplex[j][i] = simplex[0][i] + 0.5 * (simplex[j][i] - simplex[0][i]);
            f[j] = cost(simplex[j]);
          }
        }
      }
    }
    std::size_t best = static_cast<std::size_t>(std::min_element(f.begin(), f.end()) - f.begin());
    std::vector<double> gains(n);
    for (std::size_t i = 0; i < n; ++i) {
      gains[i] = std::exp(simplex[best][i]);
      log << c.name << "," << c.gains[i] << "," << gains[i] << "," << evaluations << "," << f[best] << "\n";
    }
    return gains;
  }

  // The gains as written in the model (the tuning's starting point).
  static std::vector<double> nominalGains(const pneumo::structure::CompiledModel& model, const Controller& c) {
    std::vector<double> values = pneumo::sim::parameterValues(model, {});
    std::vector<double> out;
    for (const std::string& g : c.gains) {
      int var = model.flat.find(g);
      if (var < 0) throw std::runtime_error(c.file + " has no parameter " + g);
      out.push_back(values[model.varInfo[var].parameter]);
    }
    return out;
  }

  static void writeTrace(const std::string& path, const TraceSink& t) {
    std::ofstream out(path);
    out << "time,desired_deg,actual_deg,error_deg\n";
    for (std::size_t i = 0; i < t.times.size(); i += 10) {
      out << t.times[i] << "," << t.desired[i] << "," << t.actual[i] << "," << t.desired[i] - t.actual[i] << "\n";
    }
  }

  std::string modelsDir_, outDir_;
  bool quick_;
  std::atomic<long> simulations_{0};
  std::mutex printMutex_;
  std::map<std::string, std::string> results_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: paper_experiments OUTDIR [--quick] [--models DIR]\n");
    return 2;
  }
  std::string out = argv[1];
  bool quick = false;
  std::string models = PNEUMO_SOURCE_DIR "/models/KneeRig";
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--quick") quick = true;
    else if (a == "--models" && i + 1 < argc) models = argv[++i];
    else {
      std::fprintf(stderr, "paper_experiments: unknown option '%s'\n", a.c_str());
      return 2;
    }
  }
  try {
    return Experiments(models, out, quick).run();
  } catch (const pneumo::lang::ModelError& e) {
    std::fputs(e.format().c_str(), stderr);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_experiments: %s\n", e.what());
    return 1;
  }
}
