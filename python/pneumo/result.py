"""pneumo.Result: a simulation's columns as NumPy arrays, and reading pneumo's CSV files."""

import numpy as np


class Result:
    """The output of Model.simulate (or a trajectory of Model.optimize).

    r.time and r["name"] are float64 NumPy arrays that own the engine's column buffers (no
    copy); r.names lists the columns; r.stats holds the solver statistics of the run (steps,
    residual_evaluations, jacobian_evaluations, lu_factorizations, time_events, state_events,
    simulate_ms, the span and tolerances used, ...); r.units maps each column to its unit.
    """

    def __init__(self, time, names, columns, stats=None, units=None):
        self.time = time
        self.names = list(names)
        self._columns = dict(zip(self.names, columns))
        self.stats = dict(stats or {})
        self.units = dict(units or {})

    def __getitem__(self, name):
        if name == "time":
            return self.time
        try:
            return self._columns[name]
        except KeyError:
            near = [n for n in self.names if name in n or n in name]
            hint = f"; columns with a similar name: {', '.join(near)}" if near else ""
            raise KeyError(f"the result has no column '{name}'{hint}") from None

    def __contains__(self, name):
        return name == "time" or name in self._columns

    def __len__(self):
        return len(self.time)

    def __repr__(self):
        return f"<pneumo.Result {len(self.time)} rows x {len(self.names)} columns>"

    def columns(self):
        """{name: array} of every column but time."""
        return dict(self._columns)

    def to_pandas(self):
        """A pandas DataFrame with a time column and one column per variable."""
        import pandas as pd
        data = {"time": self.time}
        data.update(self._columns)
        return pd.DataFrame(data, copy=False)

    def to_csv(self, path):
        """Writes the columns as pneumo's CSV (time,<names>), each value in the shortest form
        that reads back to the same double."""
        with open(path, "w") as f:
            _write_csv(f, self)

    def plot(self, names=None, *, title=None, file=None):
        """Plots columns against time with matplotlib, one panel per unit (units on the axes).
        Returns the figure; with file= saves it there too (the Agg backend: no display)."""
        from . import plot as _plot
        return _plot.plot_result(self, names, title=title, file=file)


def _write_csv(f, result):
    f.write(",".join(["time"] + result.names) + "\n")
    data = np.column_stack([result.time] + [result._columns[n] for n in result.names])
    # repr gives the shortest text that reads back to the same double.
    for row in data.tolist():
        f.write(",".join(map(repr, row)) + "\n")


def read_csv(path):
    """Reads a CSV that `pneumo simulate` (or Result.to_csv) wrote into a Result.

    Raises ValueError for a file `pneumo simulate` marked incomplete (its last line
    "# incomplete ...").
    """
    with open(path) as f:
        header = f.readline().strip()
        lines = [line for line in f if line.strip()]
    if lines and lines[-1].startswith("#"):
        raise ValueError(f"{path}: the run that wrote it did not finish ({lines[-1].strip()})")
    names = header.split(",")
    if not names or names[0] != "time":
        raise ValueError(f"{path}: not a pneumo result (its first column is not 'time')")
    if lines:
        data = np.loadtxt(lines, delimiter=",", ndmin=2, dtype=np.float64)
    else:
        data = np.empty((0, len(names)))
    columns = [np.ascontiguousarray(data[:, k]) for k in range(1, len(names))]
    return Result(np.ascontiguousarray(data[:, 0]), names[1:], columns)
