"""Parameter sweeps: many simulations of one model, on this machine or on a Dask cluster.

    import pneumo
    cases = pneumo.grid(**{"tank.V": [1e-4, 2e-4], "tank.p_start": [5e5, 6e5, 7e5]})
    df = pneumo.sweep("examples/tank/TankDischarge.mo", cases, stop=1.0, vars=["tank.p"],
                      metrics={"p_end": lambda r: r["tank.p"][-1]})

The result is a pandas DataFrame, one row per case: "case" (its index in cases), the case's
parameters, the metrics, "status" ("ok" or "failed") and "error" (the message of a failed
case). Without a client the cases run on threads of this process, one per core (the
simulations release the GIL); with a dask.distributed.Client they run on its workers, each of
which loads and compiles the model once and keeps it for all its cases.

With outdir, each finished case is written at once (cases/NNNNNN.json, and its columns as
cases/NNNNNN.csv), and summary.csv is kept up to date; every file is written to a temporary
name and renamed, so none is ever half written. Running the same sweep again reads what is
there and runs only the cases that are missing, so an interrupted sweep resumes.

As a command, `python3 -m pneumo.sweep SPEC.toml [--scheduler ADDRESS | --local N] [-o OUTDIR]`
runs the sweep a TOML file describes (docs/python.md).
"""

import argparse
import concurrent.futures
import hashlib
import itertools
import json
import math
import os
import re
import sys
import tempfile
import threading
import time
import types

import numpy as np

__all__ = ["sweep", "grid", "sample", "Metric", "run_spec", "main"]


def grid(**values):
    """Every combination of the given values: grid(a=[1, 2], b=[3, 4]) gives 4 cases, the last
    name varying fastest. Names with dots go in as grid(**{"tank.V": [...]})."""
    names = list(values)
    return [dict(zip(names, combo)) for combo in
            itertools.product(*([float(v) for v in values[n]] for n in names))]


def sample(n, seed=0, **distributions):
    """n random cases, the same for the same seed. Each distribution is one of
    (low, high) or {"uniform": [low, high]}, {"loguniform": [low, high]},
    {"normal": [mean, sd]}, {"choice": [v1, v2, ...]}."""
    rng = np.random.default_rng(seed)
    columns = {}
    for name, d in distributions.items():
        if isinstance(d, (tuple, list)) and len(d) == 2 and not isinstance(d, dict):
            d = {"uniform": list(d)}
        if not isinstance(d, dict) or len(d) != 1:
            raise ValueError(f"sample: '{name}' needs one of uniform, loguniform, normal, choice")
        (kind, args), = d.items()
        if kind == "uniform":
            columns[name] = rng.uniform(args[0], args[1], n)
        elif kind == "loguniform":
            columns[name] = np.exp(rng.uniform(math.log(args[0]), math.log(args[1]), n))
        elif kind == "normal":
            columns[name] = rng.normal(args[0], args[1], n)
        elif kind == "choice":
            columns[name] = rng.choice(np.asarray(args, dtype=float), n)
        else:
            raise ValueError(f"sample: unknown distribution '{kind}' for '{name}' "
                             "(uniform, loguniform, normal, choice)")
    return [{name: float(columns[name][k]) for name in columns} for k in range(n)]


class Metric:
    """A number from a result: kind ("max", "min", "mean", "rms", "final") of an expression
    "a", "|a|", "a - b" or "|a - b|" (a, b column names or numbers) over the rows whose time
    is in window (t0, t1), both ends included; the whole run without a window."""

    _EXPR = re.compile(r"^\s*(\|)?\s*([^|\s]+)\s*(?:-\s*([^|\s]+))?\s*(\|)?\s*$")

    def __init__(self, kind, expression, window=None):
        if kind not in ("max", "min", "mean", "rms", "final"):
            raise ValueError(f"metric kind '{kind}': use max, min, mean, rms or final")
        m = self._EXPR.match(expression)
        if not m or bool(m.group(1)) != bool(m.group(4)):
            raise ValueError(f"metric '{expression}': write 'a', '|a|', 'a - b' or '|a - b|'")
        self.kind, self.expression = kind, expression
        self.absolute, self.a, self.b = bool(m.group(1)), m.group(2), m.group(3)
        self.window = None if window is None else (float(window[0]), float(window[1]))

    def columns(self):
        """The result columns the metric reads."""
        return [x for x in (self.a, self.b) if x is not None and not _is_number(x)]

    def __call__(self, r):
        values = self._operand(r, self.a)
        if self.b is not None:
            values = values - self._operand(r, self.b)
        values = np.broadcast_to(values, r.time.shape)
        if self.window is not None:
            keep = (r.time >= self.window[0]) & (r.time <= self.window[1])
            if not keep.any():
                raise ValueError(f"no output row in the window {self.window}")
            values = values[keep]
        if self.absolute:
            values = np.abs(values)
        if self.kind == "max":
            return float(np.max(values))
        if self.kind == "min":
            return float(np.min(values))
        if self.kind == "mean":
            return float(np.mean(values))
        if self.kind == "rms":
            return float(np.sqrt(np.mean(values * values)))
        return float(values[-1])

    @staticmethod
    def _operand(r, x):
        return float(x) if _is_number(x) else r[x]

    def __repr__(self):
        w = f", window={self.window}" if self.window else ""
        return f"Metric({self.kind!r}, {self.expression!r}{w})"


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


# Models loaded in this process, by how they were loaded: a Dask worker compiles a model once
# and runs all its cases on it (pneumo.Model pickles as its load arguments, see _reload).
_models = {}
_models_lock = threading.Lock()


def _cached_model(source, overrides, native):
    key = (source, overrides, native)
    with _models_lock:
        model = _models.get(key)
        if model is None:
            from . import _load_source
            model = _load_source(source)
            for name, value in overrides:
                model.set_parameter(name, value)
            if native:
                model.compile_native()
            _models[key] = model
        return model


def _run_case(model, index, params, simulate, metrics, keep):
    """One case: simulate and compute the metrics. Never raises for a model or solver error,
    or a metric that fails: they go into the record, status "failed"."""
    from ._errors import ModelError
    record = {"case": index, **params}
    result = None
    began = time.perf_counter()
    try:
        result = model.simulate(set=params, **simulate)
        for name, metric in metrics.items():
            try:
                record[name] = float(metric(result))
            except Exception as e:
                raise _MetricError(f"metric '{name}': {type(e).__name__}: {e}") from e
        record["status"], record["error"] = "ok", ""
    except (ModelError, _MetricError) as e:
        record["status"], record["error"] = "failed", str(e).splitlines()[0] if str(e) else ""
        if isinstance(e, ModelError):
            record["error"] = _one_line(e)
    record["seconds"] = time.perf_counter() - began
    return record, (result if keep and record["status"] == "ok" else None)


class _MetricError(Exception):
    pass


def _one_line(e):
    where = f"{e.file}:{e.line}:{e.column}: " if e.file else ""
    at = f" (t = {e.time:g} s)" if e.kind == "solver" and e.time else ""
    return f"{where}{e.kind} error: {e.message}{at}"


def _case_key(source, params, simulate, metrics):
    # What a stored case must match to be reused: the model as loaded, the case, the run's
    # options and the metrics (a Metric by its definition, a function by its name only, as
    # its code cannot be compared).
    text = json.dumps({"model": repr(source), "params": params,
                       "simulate": {k: repr(v) for k, v in sorted(simulate.items())},
                       "metrics": {k: repr(v) if isinstance(v, Metric) else "function"
                                   for k, v in sorted(metrics.items())}},
                      sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def _write_atomically(path, write):
    folder = os.path.dirname(path) or "."
    fd, temp = tempfile.mkstemp(dir=folder, prefix=os.path.basename(path) + ".", suffix=".part")
    try:
        with os.fdopen(fd, "w") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temp, path)
    except BaseException:
        if os.path.exists(temp):
            os.unlink(temp)
        raise


class _Store:
    """The files of a sweep with outdir: one record (and result) per case, and the summary."""

    def __init__(self, outdir):
        self.outdir = outdir
        self.cases = os.path.join(outdir, "cases")
        os.makedirs(self.cases, exist_ok=True)
        self._last_summary = 0.0

    def layout(self, parameters, metrics):
        path = os.path.join(self.outdir, "sweep.json")
        _write_atomically(path, lambda f: json.dump({"parameters": parameters,
                                                     "metrics": metrics}, f))

    def done(self, index, key):
        path = os.path.join(self.cases, f"{index:06d}.json")
        try:
            with open(path) as f:
                record = json.load(f)
        except (OSError, ValueError):
            return None
        return record if record.get("key") == key else None

    def save(self, record, result):
        from .result import _write_csv
        stem = os.path.join(self.cases, f"{record['case']:06d}")
        if result is not None:
            _write_atomically(stem + ".csv", lambda f: _write_csv(f, result))
        _write_atomically(stem + ".json", lambda f: json.dump(record, f))

    def summary(self, frame, force=False):
        now = time.monotonic()
        if force or now - self._last_summary > 2.0:
            self._last_summary = now
            path = os.path.join(self.outdir, "summary.csv")
            _write_atomically(path, lambda f: frame().to_csv(f, index=False, float_format="%.17g"))


class _Progress:
    def __init__(self, total, done, failed, enabled):
        self.failed = failed
        self.bar = None
        if enabled:
            from tqdm import tqdm
            self.bar = tqdm(total=total, initial=done, unit="case", file=sys.stderr,
                            dynamic_ncols=True, smoothing=0.1)
            self.bar.set_postfix(failed=failed)

    def update(self, failed):
        if failed:
            self.failed += 1
        if self.bar is not None:
            if failed:
                self.bar.set_postfix(failed=self.failed, refresh=False)
            self.bar.update(1)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def sweep(model, cases, *, stop, vars, metrics=None, client=None, outdir=None, workers=None,
          progress=True, keep_results=None, on_case=None, retry_failed=False, batch=None,
          **options):
    """Runs every case and returns a DataFrame, one row per case (see the module's doc).

    model: a path or a pneumo.Model (with a client it is sent as the way it was loaded, and
    each worker process loads it once); cases: a list of {parameter: value}; stop, vars and
    options (start, interval, rtol, atol, init, error_test, ...) as for Model.simulate;
    metrics: {name: function of a Result giving a number} (a failing one fails the case);
    client: a dask.distributed.Client; outdir: write and resume there; workers: threads
    without a client (default: one per core); progress: a bar on stderr (cases done, failed,
    time left); on_case(record): called in this process as each case finishes;
    retry_failed: run again the failed cases a resumed sweep finds; batch: cases per Dask
    task (default: about 8 tasks per worker thread).
    """
    import pandas as pd
    from . import Model, load

    if not isinstance(model, Model):
        model = load(model)
    metrics = dict(metrics or {})
    simulate = dict(options, stop=stop, vars=list(vars))
    cases = [{str(k): float(v) for k, v in c.items()} for c in cases]
    source = model.__reduce__()[1]
    keys = [_case_key(source, c, simulate, metrics) for c in cases]
    store = _Store(outdir) if outdir else None
    keep = store is not None if keep_results is None else keep_results

    records = [None] * len(cases)
    todo = []
    for k, case in enumerate(cases):
        old = store.done(k, keys[k]) if store else None
        if old is not None and (old["status"] == "ok" or not retry_failed):
            old.pop("key", None)
            records[k] = old
        else:
            todo.append(k)

    param_names = list(dict.fromkeys(n for c in cases for n in c))

    def frame():
        rows = [r for r in records if r is not None]
        df = pd.DataFrame(rows)
        ordered = ["case"] + param_names + list(metrics) + ["status", "error", "seconds"]
        for name in ordered:
            if name not in df.columns:
                df[name] = np.nan if name not in ("status", "error") else ""
        df = df[ordered].sort_values("case", kind="stable").reset_index(drop=True)
        df.attrs.update(parameters=param_names, metrics=list(metrics))
        return df

    if store:
        store.layout(param_names, list(metrics))
    failed = sum(1 for r in records if r is not None and r["status"] != "ok")
    bar = _Progress(len(cases), len(cases) - len(todo), failed, progress)

    def finished(record, result):
        k = record["case"]
        records[k] = record
        if store:
            store.save({**record, "key": keys[k]}, result)
            store.summary(frame)
        bar.update(record["status"] != "ok")
        if on_case is not None:
            on_case(record)

    try:
        if client is None:
            _run_on_threads(model, cases, todo, simulate, metrics, keep, workers, finished)
        else:
            _run_on_dask(client, model, cases, todo, keys, simulate, metrics, keep, batch,
                         finished)
    finally:
        bar.close()
        if store and any(r is not None for r in records):
            store.summary(frame, force=True)
    return frame()


def _run_on_threads(model, cases, todo, simulate, metrics, keep, workers, finished):
    workers = workers or os.cpu_count() or 1
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=workers)
    try:
        futures = [pool.submit(_run_case, model, k, cases[k], simulate, metrics, keep)
                   for k in todo]
        for future in concurrent.futures.as_completed(futures):
            finished(*future.result())
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _run_cases(model, batch, simulate, metrics, keep):
    """A Dask task: several cases, one after the other, on the worker's cached model."""
    return [_run_case(model, k, params, simulate, metrics, keep) for k, params in batch]


def _batch_size(client, count, batch):
    if batch:
        return max(1, int(batch))
    # Some 8 tasks per worker thread: few enough that Dask's cost per task (about 1 ms, far
    # more on a loaded machine) spreads over several cases, enough to balance the load.
    threads = sum(client.nthreads().values()) or 1
    return max(1, math.ceil(count / (8 * threads)))


def _run_on_dask(client, model, cases, todo, keys, simulate, metrics, keep, batch, finished):
    from distributed import as_completed
    size = _batch_size(client, len(todo), batch)
    batches = [todo[i:i + size] for i in range(0, len(todo), size)]
    # Task keys carry the cases' hashes: the same cases submitted twice are one task. A task
    # only computes (the files are written here), so Dask may run it again whole when its
    # worker dies.
    futures = {}
    for b in batches:
        digest = hashlib.sha1("".join(keys[k] for k in b).encode()).hexdigest()[:16]
        future = client.submit(_run_cases, model, [(k, cases[k]) for k in b], simulate, metrics,
                               keep, key=f"pneumo-cases-{b[0]}-{len(b)}-{digest}", pure=False,
                               retries=2)
        futures[future] = b
    try:
        for future in as_completed(list(futures)):
            try:
                done = future.result()
            except Exception as e:
                # The cases could not run at all (their workers kept dying: KilledWorker).
                done = [({"case": k, **cases[k], "status": "failed",
                          "error": f"{type(e).__name__}: {e}", "seconds": float("nan")}, None)
                        for k in futures[future]]
            for record, result in done:
                finished(record, result)
            future.release()
    finally:
        client.cancel([f for f in futures if not f.done()])


# ---- the command: a sweep described in TOML --------------------------------------------


def _range_values(name, spec):
    if isinstance(spec, list):
        return [float(v) for v in spec]
    if isinstance(spec, dict) and "range" in spec:
        low, high = spec["range"]
        steps = int(spec.get("steps", 2))
        if spec.get("log"):
            return [float(v) for v in np.geomspace(low, high, steps)]
        return [float(v) for v in np.linspace(low, high, steps)]
    if isinstance(spec, (int, float)):
        return [float(spec)]
    raise ValueError(f"parameter '{name}': give a list of values or {{range = [low, high], "
                     "steps = N}}")


def read_spec(path):
    """The sweep a TOML file describes: (model, cases, simulate options, metrics)."""
    import tomllib
    from . import load
    with open(path, "rb") as f:
        spec = tomllib.load(f)
    folder = os.path.dirname(os.path.abspath(path))
    if "model" not in spec:
        raise ValueError(f"{path}: no 'model' (the model file, relative to the spec's folder)")
    libraries = [os.path.join(folder, p) for p in spec.get("libraries", [])]
    model = load(os.path.join(folder, spec["model"]), spec.get("class"), libraries)
    if "parameters" in spec and "sample" in spec:
        raise ValueError(f"{path}: give either [parameters] (a grid) or [sample], not both")
    if "sample" in spec:
        s = spec["sample"]
        cases = sample(int(s["n"]), int(s.get("seed", 0)), **s.get("parameters", {}))
    else:
        cases = grid(**{n: _range_values(n, v) for n, v in spec.get("parameters", {}).items()})
    metrics = {}
    for name, m in spec.get("metrics", {}).items():
        kinds = [k for k in ("max", "min", "mean", "rms", "final") if k in m]
        if len(kinds) != 1:
            raise ValueError(f"{path}: metric '{name}' needs one of max, min, mean, rms, final")
        metrics[name] = Metric(kinds[0], m[kinds[0]], m.get("window"))
    simulate = {k: spec[k] for k in ("start", "stop", "interval", "rtol", "atol", "init",
                                     "error_test") if k in spec}
    if "stop" not in simulate:
        raise ValueError(f"{path}: no 'stop' time")
    columns = list(spec.get("vars", []))
    for m in metrics.values():
        columns += [c for c in m.columns() if c not in columns]
    simulate["vars"] = columns
    return model, cases, simulate, metrics


def run_spec(path, *, scheduler=None, local=None, outdir=None, progress=True):
    """Runs the sweep of a TOML spec (what `python3 -m pneumo.sweep` does); returns the DataFrame."""
    model, cases, simulate, metrics = read_spec(path)
    stop = simulate.pop("stop")
    columns = simulate.pop("vars")
    if scheduler is None and not local:
        return sweep(model, cases, stop=stop, vars=columns, metrics=metrics, outdir=outdir,
                     progress=progress, **simulate)
    from distributed import Client, LocalCluster
    if scheduler is not None:
        with Client(scheduler, timeout=30) as client:
            return sweep(model, cases, stop=stop, vars=columns, metrics=metrics, client=client,
                         outdir=outdir, progress=progress, **simulate)
    with LocalCluster(n_workers=int(local), threads_per_worker=1, processes=True,
                      host="127.0.0.1", dashboard_address=None) as cluster, \
            Client(cluster) as client:
        return sweep(model, cases, stop=stop, vars=columns, metrics=metrics, client=client,
                     outdir=outdir, progress=progress, **simulate)


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python3 -m pneumo.sweep",
        description="Runs the parameter sweep a TOML file describes and prints its summary "
                    "(one row per case) as CSV.")
    parser.add_argument("spec", help="the sweep's TOML file (docs/python.md)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="a Dask scheduler (tcp://host:8786) whose workers run the cases")
    where.add_argument("--local", metavar="N", type=int,
                       help="start N local Dask worker processes (default: threads of this process)")
    parser.add_argument("-o", "--outdir", help="write each case and summary.csv there; resume")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if args.local is not None and args.local < 1:
        parser.error("--local needs at least 1 worker")
    from ._errors import ModelError
    try:
        df = run_spec(args.spec, scheduler=args.scheduler, local=args.local, outdir=args.outdir,
                      progress=not args.no_progress)
    except (ModelError, ValueError, OSError, KeyError) as e:
        print(f"{args.spec}: error: {e}" if not isinstance(e, ModelError) else str(e),
              file=sys.stderr)
        return 1
    df.to_csv(sys.stdout, index=False, float_format="%.17g")
    failed = int((df["status"] != "ok").sum())
    print(f"{len(df)} cases, {failed} failed" + (f"; {args.outdir}/summary.csv" if args.outdir
                                                  else ""), file=sys.stderr)
    return 0


class _CallableModule(types.ModuleType):
    """pneumo.sweep is this module and the function at once: pneumo.sweep(model, cases, ...)."""

    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)


if __name__ == "__main__":
    # Run the functions of the imported module, not of __main__, so Dask workers find them.
    import importlib
    sys.exit(importlib.import_module("pneumo.sweep").main())
else:
    sys.modules[__name__].__class__ = _CallableModule
