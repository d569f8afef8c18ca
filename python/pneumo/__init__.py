"""pneumo from Python: load, inspect, simulate, generate code for and optimise a model.

    import pneumo
    m = pneumo.load("examples/tank/TankDischarge.mo")
    r = m.simulate(stop=1.0, vars=["tank.p"], set={"tank.V": 2e-4})
    r.time, r["tank.p"]          # NumPy arrays
    r.to_pandas(); r.plot(["tank.p"])

Sweeps: pneumo.sweep(model, cases, stop=..., vars=[...]) (see pneumo.sweep). The C++ engine
is the public C++ API (include/pneumo); docs/python.md describes the whole module.
"""

import os
from collections import namedtuple

from . import _pneumo
from ._errors import ModelError
from .result import Result, read_csv

__all__ = ["load", "load_string", "Model", "Result", "ModelError", "Parameter", "Variable",
           "read_csv", "sweep", "grid", "sample", "LinearModel", "read_linear_model", "bode", "fit"]

# A linear model dx = A x + B u, y = C x + D u at an operating point (Model.linearize):
# names (states, inputs, outputs), the operating point (time, state_values, ...) and the
# matrices A, B, C, D as 2-D NumPy arrays; to_json() is LIN.json, to_modelica(name) the
# Modelica model of `pneumo linearize --format modelica`.
LinearModel = _pneumo.LinearModel

# One parameter: its value now, unit, description, bounds (None: unbounded) and whether
# set= and Model.set_parameter may change it.
Parameter = namedtuple("Parameter", "value unit description min max settable")
# One flat variable: its kind (state, algebraic, alias, input, discrete, parameter, constant),
# unit and description.
Variable = namedtuple("Variable", "kind unit description")


def load(path, model=None, libraries=(), *, strict_units=False, bundled_library=True):
    """Parses, flattens and compiles a model file once (as `pneumo check FILE` does).

    model picks a class (--model; default: the last model in the file), libraries are
    folders searched after the bundled component library (-L). Raises ModelError with the
    file, line and column of the first error.
    """
    path = os.fspath(path)
    libraries = [os.fspath(p) for p in libraries]
    native = _pneumo.Model.load(path, model or "", libraries, strict_units, bundled_library)
    return Model(native, ("file", os.path.abspath(path), model or "",
                          tuple(os.path.abspath(p) for p in libraries), strict_units,
                          bundled_library))


def load_string(text, file_name="model.mo", model=None, libraries=(), *, strict_units=False,
                bundled_library=True):
    """The same as load for model text held in memory; file_name names it in errors."""
    libraries = [os.fspath(p) for p in libraries]
    native = _pneumo.Model.load_string(text, file_name, model or "", libraries, strict_units,
                                       bundled_library)
    return Model(native, ("text", text, file_name, model or "", tuple(libraries), strict_units,
                          bundled_library))


def _reload(source, overrides, native):
    """Rebuilds a pickled Model (in another process: a Dask worker), once per process."""
    from . import sweep as _sweep_module
    return _sweep_module._cached_model(source, overrides, native)


def _load_source(source):
    if source[0] == "file":
        _, path, model, libraries, strict, bundled = source
        return load(path, model, libraries, strict_units=strict, bundled_library=bundled)
    _, text, file_name, model, libraries, strict, bundled = source
    return load_string(text, file_name, model, libraries, strict_units=strict,
                       bundled_library=bundled)


class Model:
    """A loaded, compiled model. Make one with pneumo.load.

    simulate, check, codegen and optimize may run from several threads at once (they release
    the GIL); set_parameter, reset_parameters and compile_native must not overlap them.
    A Model pickles as the way it was loaded (file, class, libraries, set_parameter values),
    so it can be sent to other processes, which load it again (once per process).
    """

    def __init__(self, native, source):
        self._native = native
        self._source = source
        self._overrides = {}
        self._native_code = False
        self._variables = None

    def __reduce__(self):
        return (_reload, (self._source, tuple(self._overrides.items()), self._native_code))

    def __repr__(self):
        return f"<pneumo.Model {self.name}>"

    @property
    def name(self):
        """The model's class name."""
        return self._native.name

    @property
    def path(self):
        """The model file (None for a model loaded from text)."""
        return self._source[1] if self._source[0] == "file" else None

    @property
    def parameters(self):
        """{name: Parameter(value, unit, description, min, max, settable)} in declaration order."""
        return {p[0]: Parameter(*p[1:]) for p in self._native.parameters()}

    @property
    def variables(self):
        """{name: Variable(kind, unit, description)} for every flat variable, in declaration order."""
        if self._variables is None:
            self._variables = {v[0]: Variable(*v[1:]) for v in self._native.variables()}
        return dict(self._variables)

    def units(self):
        """{name: unit} of every variable and parameter (the unit is "" when none is declared)."""
        units = {name: p.unit for name, p in self.parameters.items()}
        if self._variables is None:
            self.variables
        units.update({name: v.unit for name, v in self._variables.items()})
        return units

    def parameter(self, name):
        """One parameter's current value."""
        return self._native.parameter(name)

    def set_parameter(self, name, value):
        """Sets a parameter for every later run (checked at once against its min/max)."""
        self._native.set_parameter(name, float(value))
        self._overrides[name] = float(value)

    def reset_parameters(self):
        """Back to the values in the model text."""
        self._native.reset_parameters()
        self._overrides.clear()

    def flat_text(self):
        """The flat model as Modelica-like text (`pneumo flatten`)."""
        return self._native.flat_text()

    def check(self, init="start"):
        """What `pneumo check` reports, as a dict (balance, index, sizes, loops, states, unit
        warnings); raises ModelError as `pneumo check` fails."""
        return self._native.check(init)

    def compile_native(self):
        """Builds native residual, Jacobian and root functions (`simulate --compile`); later
        runs use them (the same values bit for bit). Returns (ok, why-not)."""
        ok, why = self._native.compile_native()
        self._native_code = self._native_code or ok
        return ok, why

    def simulate(self, *, start=None, stop=None, interval=None, rtol=None, atol=None, set=None,
                 vars=None, init="start", error_test="default", vector_kernels="pneumo",
                 native=True, solver="ida", step=None):
        """Simulates as `pneumo simulate` with the same options (bit for bit).

        solver: "ida" (variable step and order, the default), or a fixed-step scheme of the
        generated runtime ("sdirk2", "sdirk3", "bdf2", "euler", `--solver`) with the step
        step= (`--step`; unset: the output interval, at most 1 ms).
        Unset span and tolerances come from the model's experiment annotation. set= gives
        parameter values for this run only ({name: value}); vars= the output columns (default:
        every variable). Returns a Result. The GIL is released while the run goes on.
        """
        if vector_kernels not in ("pneumo", "sundials"):
            raise ValueError("vector_kernels is 'pneumo' or 'sundials'")
        values = [(k, float(v)) for k, v in (set or {}).items()]
        columns = [vars] if isinstance(vars, str) else list(vars or [])
        time, names, data, stats = self._native.simulate(
            _number(start), _number(stop), _number(interval), _number(rtol), _number(atol),
            columns, values, init, error_test, vector_kernels == "sundials", native, solver,
            _number(step))
        return Result(time, names, data, stats, self._units_of(names))

    def codegen(self, directory, *, step=None, name="", scheme="sdirk2", newton=2, substeps=1,
                dense_max=32, fmu=False, controller="", plant=""):
        """Writes the fixed-step C++ of `pneumo codegen -o DIRECTORY` (and the FMU with
        fmu=True). Returns a dict: name, directory, step, files, notes, fmu."""
        return self._native.generate_code(os.fspath(directory), _number(step), name, scheme,
                                          int(newton), int(substeps), int(dense_max), bool(fmu),
                                          controller, plant)

    def optimize(self, *, scheme="default", order=0, intervals=0, guess=None, continuation=True,
                 ipopt=None, interval=None, print_level=0):
        """Solves the model's optimization class by collocation and Ipopt (`pneumo optimize`).

        Returns a dict: objective, status (Ipopt's outcome), iterations, final_time,
        free_parameters {name: value}, max_collocation_defect, max_residual, trajectory and
        inputs (Results), notes.
        """
        options = [(str(k), str(v)) for k, v in (ipopt or {}).items()]
        out = self._native.optimize(scheme, int(order), int(intervals),
                                    os.fspath(guess) if guess else "", bool(continuation), options,
                                    _number(interval), int(print_level))
        for table in ("trajectory", "inputs"):
            time, names, data = out[table]
            out[table] = Result(time, names, data, {}, self._units_of(names))
        return out

    def linearize(self, *, at=None, start=None, init="start", set=None, rtol=None,
                  interval=None, inputs=None, outputs=None):
        """The linear model at an operating point, as `pneumo linearize` computes it.

        at= simulates from the start to that time first (else the initialisation's point);
        init="steady" linearises at a steady state. inputs= (top-level inputs or parameters)
        and outputs= (any variables) default to the model's top-level inputs and outputs.
        Returns a LinearModel. Raises ModelError as the command does.
        """
        values = [(k, float(v)) for k, v in (set or {}).items()]
        return self._native.linearize(_number(at), _number(start), init, values, _number(rtol),
                                      _number(interval), None if inputs is None else list(inputs),
                                      None if outputs is None else list(outputs))

    def _units_of(self, names):
        if self._variables is None:
            self.variables
        return {n: self._variables[n].unit if n in self._variables else "" for n in names}


def read_linear_model(path):
    """A LinearModel from a LIN.json that `pneumo linearize` (or LinearModel.to_json) wrote."""
    return _pneumo.read_linear_model(os.fspath(path))


def bode(lin, input=None, output=None, *, from_hz=None, to_hz=None, points=400):
    """The frequency response from one input to one output, as `pneumo bode` computes it.

    lin is a LinearModel or the path of a LIN.json; input and output are names (each may be
    left out when the model has only one). The range defaults to that of `pneumo bode` (a
    decade below the slowest and above the fastest non-zero eigenvalue of A). Returns a
    pandas DataFrame with the columns hz, magnitude_db and phase_deg (unwrapped).
    """
    import pandas
    if not isinstance(lin, _pneumo.LinearModel):
        lin = read_linear_model(lin)

    def index(names, name, what):
        if name is None:
            if len(names) != 1:
                raise ValueError(f"the linear model has {len(names)} {what}s: name one of "
                                 f"{', '.join(names)}")
            return 0
        if name not in names:
            raise ValueError(f"the linear model has no {what} '{name}'; its {what}s: "
                             f"{', '.join(names)}")
        return names.index(name)

    i, o = index(lin.inputs, input, "input"), index(lin.outputs, output, "output")
    lo, hi = _pneumo.default_frequency_range(lin)
    lo = lo if from_hz is None else float(from_hz)
    hi = hi if to_hz is None else float(to_hz)
    if not (0 < lo < hi) or int(points) < 2:
        raise ValueError("bode needs 0 < from_hz < to_hz and at least 2 points")
    hz, db, deg = _pneumo.frequency_response(lin, i, o, lo, hi, int(points))
    return pandas.DataFrame({"hz": hz, "magnitude_db": db, "phase_deg": deg})


def fit(path, data, params, *, model=None, libraries=(), inputs_from=(), weights=None, set=None,
        method="collocation", mesh=1, order=3, hessian="gauss-newton", ipopt=None, rtol=1e-8,
        max_iterations=100, substeps=4, strict_units=False, bundled_library=True):
    """Least-squares estimates of params from measured trajectories, as `pneumo fit` does.

    data is a CSV path or a list of them (one per experiment; columns naming top-level inputs
    are replayed), inputs_from one more input file per experiment, weights a dict of the
    measured variables' weights, set a dict of parameter values (the starting values among
    them). method is "collocation" (Ipopt on the collocation transcription; mesh intervals per
    sampling interval, order Radau points, hessian "gauss-newton", "exact" or
    "gauss-newton-only", ipopt a dict of Ipopt options) or "shooting". Returns a dict laid out
    as FIT.json (parameters with value, stderr, initial, min, max; correlation as a 2-D NumPy
    array; residual_rms; cost, points, iterations, converged) with series (per experiment and
    variable: time, measured, fitted). Raises ModelError as the command reports it.
    """
    if isinstance(data, (str, os.PathLike)):
        data = [data]
    if isinstance(inputs_from, (str, os.PathLike)):
        inputs_from = [inputs_from]
    if isinstance(params, str):
        params = [params]
    return _pneumo.fit(os.fspath(path), model or "", [os.fspath(p) for p in libraries],
                       strict_units, bundled_library, [os.fspath(d) for d in data],
                       [os.fspath(f) for f in inputs_from], list(params),
                       {str(k): float(v) for k, v in (weights or {}).items()},
                       [(str(k), float(v)) for k, v in (set or {}).items()], method, int(mesh),
                       int(order), hessian,
                       [(str(k), str(v)) for k, v in (ipopt or {}).items()], float(rtol),
                       int(max_iterations), int(substeps))


def _number(x):
    return None if x is None else float(x)


def __getattr__(name):
    # pneumo.sweep (a callable module), pneumo.grid and pneumo.sample load on first use, so
    # that `python3 -m pneumo.sweep` does not find the module imported already.
    if name in ("sweep", "grid", "sample"):
        import importlib
        module = importlib.import_module(".sweep", __name__)
        return module if name == "sweep" else getattr(module, name)
    if name == "plot":
        import importlib
        return importlib.import_module(".plot", __name__)
    raise AttributeError(f"module 'pneumo' has no attribute '{name}'")
