// The C++ half of the Python module `pneumo` (pneumo._pneumo): the public C++ API
// (include/pneumo) as plain Python values. The pure-Python package (python/pneumo) builds the
// user-facing classes (Model, Result, ModelError) on top of it.
//
// Results go to NumPy without copying element by element: each std::vector<double> column of
// a pneumo::Table is moved into a heap object owned by a capsule, and the array views its
// buffer. Every call that compiles, simulates, generates code or optimises releases the GIL,
// so Python threads run them in parallel (the const calls of pneumo::Model are thread-safe).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pneumo/control.h"
#include "pneumo/flat_model.h"
#include "pneumo/model.h"

namespace py = pybind11;

namespace {

const char* kindName(pneumo::ErrorKind k) {
  switch (k) {
    case pneumo::ErrorKind::Model:
      return "model";
    case pneumo::ErrorKind::Parameter:
      return "parameter";
    case pneumo::ErrorKind::Solver:
      return "solver";
    case pneumo::ErrorKind::Option:
      return "option";
    case pneumo::ErrorKind::Io:
      return "io";
    case pneumo::ErrorKind::Stopped:
      return "stopped";
    case pneumo::ErrorKind::Internal:
      break;
  }
  return "internal";
}

const char* variableKindName(pneumo::VariableKind k) {
  switch (k) {
    case pneumo::VariableKind::State:
      return "state";
    case pneumo::VariableKind::Algebraic:
      return "algebraic";
    case pneumo::VariableKind::Alias:
      return "alias";
    case pneumo::VariableKind::Input:
      return "input";
    case pneumo::VariableKind::Discrete:
      return "discrete";
    case pneumo::VariableKind::Parameter:
      return "parameter";
    case pneumo::VariableKind::Constant:
      break;
  }
  return "constant";
}

// Raises pneumo.ModelError (defined in pneumo/_errors.py) with the fields of e.
void raiseModelError(const pneumo::Error& e) {
  py::object cls = py::module_::import("pneumo._errors").attr("ModelError");
  py::list notes;
  for (const pneumo::ErrorNote& n : e.notes()) {
    notes.append(py::make_tuple(n.file, n.line, n.column, n.message));
  }
  py::object err = cls(py::arg("formatted") = e.formatted(), py::arg("message") = e.message(),
                       py::arg("kind") = kindName(e.kind()), py::arg("file") = e.file(),
                       py::arg("line") = e.line(), py::arg("column") = e.column(),
                       py::arg("instance_path") = e.instancePath(), py::arg("notes") = notes,
                       py::arg("time") = e.time());
  PyErr_SetObject(cls.ptr(), err.ptr());
}

// A column as a NumPy array that owns the vector's buffer (moved, not copied).
py::array_t<double> arrayOf(std::vector<double>&& column) {
  auto* owned = new std::vector<double>(std::move(column));
  py::capsule free(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  return py::array_t<double>({static_cast<py::ssize_t>(owned->size())}, {sizeof(double)},
                             owned->data(), free);
}

// A Table as (time, names, [columns]).
py::tuple tupleOf(pneumo::Table&& t) {
  py::list columns;
  for (std::vector<double>& c : t.columns) columns.append(arrayOf(std::move(c)));
  return py::make_tuple(arrayOf(std::move(t.time)), py::cast(t.names), columns);
}

py::dict statsOf(const pneumo::RunStats& s) {
  py::dict d;
  d["start"] = s.start;
  d["stop"] = s.stop;
  d["interval"] = s.interval;
  d["rtol"] = s.rtol;
  d["atol"] = s.atol;
  d["rows"] = s.rows;
  d["steps"] = s.steps;
  d["residual_evaluations"] = s.residualEvaluations;
  d["jacobian_evaluations"] = s.jacobianEvaluations;
  d["lu_factorizations"] = s.luFactorizations;
  d["time_events"] = s.timeEvents;
  d["state_events"] = s.stateEvents;
  d["init_iterations"] = s.initIterations;
  d["init_homotopy_steps"] = s.initHomotopySteps;
  d["init_defaulted_states"] = s.initDefaultedStates;
  d["terminated"] = s.terminated ? py::object(py::str(*s.terminated)) : py::object(py::none());
  d["simulate_ms"] = s.simulateMs;
  d["native"] = s.native;
  return d;
}

py::dict checkOf(const pneumo::CheckReport& r) {
  py::dict d;
  d["model"] = r.model;
  d["equations"] = r.equations;
  d["unknowns"] = r.unknowns;
  d["parameters"] = r.parameters;
  d["index"] = r.index;
  d["differentiations"] = r.differentiations;
  d["differentiated_equations"] = r.differentiatedEquations;
  d["dummy_derivatives"] = r.dummyDerivatives;
  d["state_selection"] = r.stateSelection;
  d["aliases"] = r.aliases;
  d["eliminated"] = r.eliminated;
  d["eliminated_in_loops"] = r.eliminatedInLoops;
  d["dae_size"] = r.daeSize;
  d["states"] = r.states;
  d["jacobian_nonzeros"] = r.jacobianNonZeros;
  d["residual_instructions"] = r.residualInstructions;
  d["residual_on_parameters"] = r.residualOnParameters;
  d["jacobian_instructions"] = r.jacobianInstructions;
  d["jacobian_on_parameters"] = r.jacobianOnParameters;
  d["block_sizes"] = r.blockSizes;
  py::list loops;
  for (const pneumo::AlgebraicLoop& l : r.loops) {
    py::dict loop;
    loop["equations"] = l.equations;
    loop["solved_explicitly"] = l.solvedExplicitly;
    loop["closed_form"] = l.closedForm;
    loop["kept_whole"] = l.keptWhole;
    loop["tearing_variables"] = l.tearingVariables;
    loops.append(loop);
  }
  d["loops"] = loops;
  d["state_names"] = r.stateNames;
  py::list warnings;
  for (const pneumo::Diagnostic& w : r.unitWarnings) warnings.append(w.formatted);
  d["unit_warnings"] = warnings;
  return d;
}

pneumo::InitMode initMode(const std::string& s) {
  if (s == "start") return pneumo::InitMode::Start;
  if (s == "steady") return pneumo::InitMode::Steady;
  throw py::value_error("init is 'start' or 'steady', not '" + s + "'");
}

pneumo::ErrorTest errorTest(const std::string& s) {
  if (s == "default") return pneumo::ErrorTest::Default;
  if (s == "states") return pneumo::ErrorTest::States;
  if (s == "all") return pneumo::ErrorTest::All;
  throw py::value_error("error_test is 'default', 'states' or 'all', not '" + s + "'");
}

pneumo::CodegenScheme codegenScheme(const std::string& s) {
  if (s == "sdirk2") return pneumo::CodegenScheme::Sdirk2;
  if (s == "sdirk3") return pneumo::CodegenScheme::Sdirk3;
  if (s == "bdf2") return pneumo::CodegenScheme::Bdf2;
  if (s == "euler") return pneumo::CodegenScheme::Euler;
  throw py::value_error("scheme is 'sdirk2', 'sdirk3', 'bdf2' or 'euler', not '" + s + "'");
}

pneumo::Solver solverOf(const std::string& s) {
  if (s == "ida") return pneumo::Solver::Ida;
  if (s == "sdirk2") return pneumo::Solver::Sdirk2;
  if (s == "sdirk3") return pneumo::Solver::Sdirk3;
  if (s == "bdf2") return pneumo::Solver::Bdf2;
  if (s == "euler") return pneumo::Solver::Euler;
  throw py::value_error("solver is 'ida', 'sdirk2', 'sdirk3', 'bdf2' or 'euler', not '" + s + "'");
}

pneumo::CollocationScheme collocationScheme(const std::string& s) {
  if (s == "default") return pneumo::CollocationScheme::Default;
  if (s == "radau") return pneumo::CollocationScheme::Radau;
  if (s == "trapezoidal") return pneumo::CollocationScheme::Trapezoidal;
  throw py::value_error("scheme is 'default', 'radau' or 'trapezoidal', not '" + s + "'");
}

pneumo::ModelOptions modelOptions(const std::string& model,
                                  const std::vector<std::string>& libraries, bool strictUnits,
                                  bool bundledLibrary) {
  pneumo::ModelOptions o;
  o.modelName = model;
  o.libraryPaths = libraries;
  o.strictUnits = strictUnits;
  o.bundledLibrary = bundledLibrary;
  return o;
}

// One Model shared between Python threads: the const calls run without the GIL.
using ModelPtr = std::shared_ptr<pneumo::Model>;

ModelPtr load(const std::string& path, const std::string& model,
              const std::vector<std::string>& libraries, bool strictUnits, bool bundled) {
  pneumo::ModelOptions o = modelOptions(model, libraries, strictUnits, bundled);
  py::gil_scoped_release unlocked;
  return std::make_shared<pneumo::Model>(pneumo::Model::fromFile(path, o));
}

ModelPtr loadString(const std::string& text, const std::string& fileName, const std::string& model,
                    const std::vector<std::string>& libraries, bool strictUnits, bool bundled) {
  pneumo::ModelOptions o = modelOptions(model, libraries, strictUnits, bundled);
  py::gil_scoped_release unlocked;
  return std::make_shared<pneumo::Model>(pneumo::Model::fromString(text, fileName, o));
}

py::tuple simulate(const pneumo::Model& m, std::optional<double> start, std::optional<double> stop,
                   std::optional<double> interval, std::optional<double> rtol,
                   std::optional<double> atol, std::vector<std::string> vars,
                   std::vector<std::pair<std::string, double>> set, const std::string& init,
                   const std::string& error, bool sundialsKernels, bool native,
                   const std::string& solver, std::optional<double> step) {
  pneumo::SimulationOptions o;
  o.start = start;
  o.stop = stop;
  o.interval = interval;
  o.rtol = rtol;
  o.atol = atol;
  o.variables = std::move(vars);
  o.parameters = std::move(set);
  o.init = initMode(init);
  o.errorTest = errorTest(error);
  o.vectorKernels =
      sundialsKernels ? pneumo::VectorKernels::Sundials : pneumo::VectorKernels::Pneumo;
  o.native = native;
  o.solver = solverOf(solver);
  o.step = step;
  pneumo::SimulationResult r;
  {
    py::gil_scoped_release unlocked;
    r = m.simulate(o);
  }
  py::tuple table = tupleOf(std::move(r.table));
  return py::make_tuple(table[0], table[1], table[2], statsOf(r.stats));
}

py::dict generateCode(const pneumo::Model& m, const std::string& directory,
                      std::optional<double> step, const std::string& name,
                      const std::string& scheme, int newton, int substeps, int denseMax, bool fmu,
                      const std::string& controller, const std::string& plant) {
  pneumo::CodegenOptions o;
  o.step = step;
  o.name = name;
  o.scheme = codegenScheme(scheme);
  o.newtonIterations = newton;
  o.substeps = substeps;
  o.denseThreshold = denseMax;
  o.fmu = fmu;
  o.controller = controller;
  o.plant = plant;
  pneumo::CodegenResult r;
  {
    py::gil_scoped_release unlocked;
    r = m.generateCode(directory, o);
  }
  py::dict d;
  d["name"] = r.name;
  d["directory"] = r.directory;
  d["step"] = r.step;
  d["files"] = r.files;
  d["notes"] = r.notes;
  d["fmu"] = r.fmu.empty() ? py::object(py::none()) : py::object(py::str(r.fmu));
  return d;
}

py::dict optimize(const pneumo::Model& m, const std::string& scheme, int order, int intervals,
                  const std::string& guess, bool continuation,
                  std::vector<std::pair<std::string, std::string>> ipopt,
                  std::optional<double> interval, int printLevel) {
  pneumo::OptimizeOptions o;
  o.scheme = collocationScheme(scheme);
  o.order = order;
  o.intervals = intervals;
  o.guessFile = guess;
  o.meshContinuation = continuation;
  o.ipopt = std::move(ipopt);
  o.interval = interval;
  o.printLevel = printLevel;
  pneumo::OptimizationResult r;
  {
    py::gil_scoped_release unlocked;
    r = m.optimize(o);
  }
  py::dict d;
  d["objective"] = r.objective;
  d["status"] = r.status;
  d["iterations"] = r.iterations;
  d["final_time"] = r.finalTime;
  py::dict free;
  for (const auto& [name, value] : r.freeParameters) free[py::str(name)] = value;
  d["free_parameters"] = free;
  d["max_collocation_defect"] = r.maxCollocationDefect;
  d["max_residual"] = r.maxResidual;
  d["trajectory"] = tupleOf(std::move(r.trajectory));
  d["inputs"] = tupleOf(std::move(r.inputs));
  d["notes"] = r.notes;
  return d;
}

// A matrix of a linear model as a 2-D NumPy array (rows x cols, copied: they are small).
py::array_t<double> arrayOf(const pneumo::Matrix& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows), static_cast<py::ssize_t>(m.cols)});
  std::copy(m.values.begin(), m.values.end(), a.mutable_data());
  return a;
}

// The linear model at an operating point (`pneumo linearize`).
pneumo::LinearModel linearize(pneumo::Model& m, std::optional<double> at,
                              std::optional<double> start, const std::string& init,
                              std::vector<std::pair<std::string, double>> values,
                              std::optional<double> rtol, std::optional<double> interval,
                              std::optional<std::vector<std::string>> inputs,
                              std::optional<std::vector<std::string>> outputs) {
  pneumo::LinearizeOptions o;
  o.at = at;
  o.start = start;
  o.init = initMode(init);
  o.parameters = std::move(values);
  o.rtol = rtol;
  o.interval = interval;
  o.inputs = std::move(inputs);
  o.outputs = std::move(outputs);
  py::gil_scoped_release unlocked;
  return m.linearize(o);
}

// Least-squares estimation (`pneumo fit`) on a model file: the result as a dict laid out as
// FIT.json, with the series measured against fitted.
py::dict fit(const std::string& path, const std::string& model,
             const std::vector<std::string>& libraries, bool strictUnits, bool bundled,
             const std::vector<std::string>& data, const std::vector<std::string>& inputsFrom,
             pneumo::FitOptions o) {
  pneumo::FitResult r;
  {
    py::gil_scoped_release unlocked;
    pneumo::FlatModel flat =
        pneumo::FlatModel::fromFile(path, modelOptions(model, libraries, strictUnits, bundled));
    std::vector<pneumo::FitExperiment> experiments;
    for (std::size_t k = 0; k < data.size(); ++k) {
      pneumo::FitExperiment e{data[k]};
      if (k < inputsFrom.size()) e.inputs.push_back(inputsFrom[k]);
      experiments.push_back(std::move(e));
    }
    r = pneumo::fitParameters(flat, experiments, o);
  }
  py::dict d;
  d["method"] = r.method;
  py::dict params;
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    py::dict p;
    p["value"] = r.value[k];
    p["stderr"] = r.stderrs[k];
    p["initial"] = r.initial[k];
    p["min"] = r.bounds[k].first;
    p["max"] = r.bounds[k].second;
    params[py::str(r.names[k])] = p;
  }
  d["parameters"] = params;
  d["correlation"] = arrayOf(r.correlation);
  py::dict rms;
  for (const auto& [name, value] : r.rms) rms[py::str(name)] = value;
  d["residual_rms"] = rms;
  py::list series;
  for (const pneumo::FitSeries& s : r.series) {
    py::dict one;
    one["experiment"] = s.experiment;
    one["variable"] = s.variable;
    one["time"] = s.time;
    one["measured"] = s.measured;
    one["fitted"] = s.fitted;
    one["rms"] = s.rms;
    series.append(one);
  }
  d["series"] = series;
  d["cost"] = r.cost;
  d["points"] = r.points;
  d["iterations"] = r.iterations;
  d["converged"] = r.converged;
  d["ipopt_status"] = r.status;
  d["notes"] = r.notes;
  d["seconds"] = r.seconds;
  return d;
}

}  // namespace

PYBIND11_MODULE(_pneumo, module) {
  module.doc() = "pneumo's C++ API (include/pneumo); use the package pneumo, not this module";

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pneumo::Error& e) {
      raiseModelError(e);
    }
  });

  py::class_<pneumo::Model, ModelPtr>(module, "Model")
      .def_static("load", &load, py::arg("path"), py::arg("model"), py::arg("libraries"),
                  py::arg("strict_units"), py::arg("bundled_library"))
      .def_static("load_string", &loadString, py::arg("text"), py::arg("file_name"),
                  py::arg("model"), py::arg("libraries"), py::arg("strict_units"),
                  py::arg("bundled_library"))
      .def_property_readonly("name", &pneumo::Model::name)
      .def("flat_text", &pneumo::Model::flatText)
      .def("parameters",
           [](const pneumo::Model& m) {
             py::list out;
             for (const pneumo::ParameterInfo& p : m.parameters()) {
               out.append(py::make_tuple(p.name, p.value, p.unit, p.description, p.min, p.max,
                                         p.settable));
             }
             return out;
           })
      .def("parameter", &pneumo::Model::parameter, py::arg("name"))
      .def("set_parameter", &pneumo::Model::setParameter, py::arg("name"), py::arg("value"))
      .def("reset_parameters", &pneumo::Model::resetParameters)
      .def("variables",
           [](const pneumo::Model& m) {
             py::list out;
             for (const pneumo::VariableInfo& v : m.variables()) {
               out.append(py::make_tuple(v.name, variableKindName(v.kind), v.unit, v.description));
             }
             return out;
           })
      .def(
          "check",
          [](const pneumo::Model& m, const std::string& init) {
            pneumo::InitMode mode = initMode(init);
            pneumo::CheckReport r;
            {
              py::gil_scoped_release unlocked;
              r = m.check(mode);
            }
            return checkOf(r);
          },
          py::arg("init"))
      .def("compile_native",
           [](pneumo::Model& m) {
             std::string why;
             bool ok;
             {
               py::gil_scoped_release unlocked;
               ok = m.compileNative(&why);
             }
             return py::make_tuple(ok, why);
           })
      .def("simulate", &simulate, py::arg("start"), py::arg("stop"), py::arg("interval"),
           py::arg("rtol"), py::arg("atol"), py::arg("vars"), py::arg("set"), py::arg("init"),
           py::arg("error_test"), py::arg("sundials_kernels"), py::arg("native"), py::arg("solver"),
           py::arg("step"))
      .def("generate_code", &generateCode, py::arg("directory"), py::arg("step"), py::arg("name"),
           py::arg("scheme"), py::arg("newton"), py::arg("substeps"), py::arg("dense_max"),
           py::arg("fmu"), py::arg("controller"), py::arg("plant"))
      .def("optimize", &optimize, py::arg("scheme"), py::arg("order"), py::arg("intervals"),
           py::arg("guess"), py::arg("continuation"), py::arg("ipopt"), py::arg("interval"),
           py::arg("print_level"))
      .def("linearize", &linearize, py::arg("at"), py::arg("start"), py::arg("init"),
           py::arg("set"), py::arg("rtol"), py::arg("interval"), py::arg("inputs"),
           py::arg("outputs"));

  py::class_<pneumo::LinearModel>(module, "LinearModel")
      .def_readonly("model", &pneumo::LinearModel::model)
      .def_readonly("time", &pneumo::LinearModel::time)
      .def_readonly("states", &pneumo::LinearModel::states)
      .def_readonly("inputs", &pneumo::LinearModel::inputs)
      .def_readonly("outputs", &pneumo::LinearModel::outputs)
      .def_readonly("state_values", &pneumo::LinearModel::stateValues)
      .def_readonly("state_derivatives", &pneumo::LinearModel::stateDerivatives)
      .def_readonly("input_values", &pneumo::LinearModel::inputValues)
      .def_readonly("output_values", &pneumo::LinearModel::outputValues)
      .def_property_readonly("A", [](const pneumo::LinearModel& l) { return arrayOf(l.A); })
      .def_property_readonly("B", [](const pneumo::LinearModel& l) { return arrayOf(l.B); })
      .def_property_readonly("C", [](const pneumo::LinearModel& l) { return arrayOf(l.C); })
      .def_property_readonly("D", [](const pneumo::LinearModel& l) { return arrayOf(l.D); })
      .def("to_json", &pneumo::linearModelJson)
      .def("to_modelica", &pneumo::linearModelModelica, py::arg("class_name"))
      .def("eigenvalue_lines", &pneumo::describeEigenvalues);
  module.def("read_linear_model", &pneumo::readLinearModel, py::arg("path"));
  module.def(
      "fit",
      [](const std::string& path, const std::string& model,
         const std::vector<std::string>& libraries, bool strictUnits, bool bundled,
         const std::vector<std::string>& data, const std::vector<std::string>& inputsFrom,
         const std::vector<std::string>& params, std::map<std::string, double> weights,
         std::vector<std::pair<std::string, double>> set, const std::string& method, int mesh,
         int order, const std::string& hessian,
         std::vector<std::pair<std::string, std::string>> ipopt, double rtol, int maxIterations,
         int substeps) {
        pneumo::FitOptions o;
        o.estimate = params;
        o.weights = std::move(weights);
        o.parameters = std::move(set);
        o.method = method;
        o.meshPerSample = mesh;
        o.order = order;
        o.hessian = hessian;
        o.ipopt = std::move(ipopt);
        o.rtol = rtol;
        o.maxIterations = maxIterations;
        o.substeps = substeps;
        return fit(path, model, libraries, strictUnits, bundled, data, inputsFrom, o);
      },
      py::arg("path"), py::arg("model"), py::arg("libraries"), py::arg("strict_units"),
      py::arg("bundled_library"), py::arg("data"), py::arg("inputs_from"), py::arg("params"),
      py::arg("weights"), py::arg("set"), py::arg("method"), py::arg("mesh"), py::arg("order"),
      py::arg("hessian"), py::arg("ipopt"), py::arg("rtol"), py::arg("max_iterations"),
      py::arg("substeps"));
  module.def("default_frequency_range", &pneumo::defaultFrequencyRange, py::arg("lin"));
  module.def(
      "frequency_response",
      [](const pneumo::LinearModel& lin, int input, int output, double from, double to,
         int points) {
        std::vector<pneumo::BodePoint> r =
            pneumo::frequencyResponse(lin, input, output, from, to, points);
        std::vector<double> hz, db, deg;
        for (const pneumo::BodePoint& p : r) {
          hz.push_back(p.hz);
          db.push_back(p.magnitudeDb);
          deg.push_back(p.phaseDeg);
        }
        return py::make_tuple(hz, db, deg);
      },
      py::arg("lin"), py::arg("input"), py::arg("output"), py::arg("from_hz"), py::arg("to_hz"),
      py::arg("points"));
}
