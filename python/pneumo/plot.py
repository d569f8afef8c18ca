"""Plots of pneumo's results with matplotlib (the Agg backend: files, no display needed).

    r.plot(["tank.p", "orifice.m_flow"])                 # one panel per unit
    python3 -m pneumo.plot out.csv --vars tank.p -o p.png
    python3 -m pneumo.plot sweep/summary.csv -o sweep.png  # a sweep: metrics per parameter

A result (Model.simulate, or a CSV `pneumo simulate` wrote) is drawn against time with one
panel per unit, the unit on its axis (units from the model; a CSV read alone has none, so
--model FILE supplies them). A sweep's summary.csv is drawn as one panel per metric and
parameter: a scatter of the metric against the parameter's values, or a box per value when
the parameter takes few distinct values (a grid).
"""

import argparse
import os
import sys

import matplotlib

if "matplotlib.pyplot" not in sys.modules:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plot_result", "plot_summary", "main"]


def _panels_by_unit(result, names):
    panels = {}
    for name in names:
        panels.setdefault(result.units.get(name, "") or "", []).append(name)
    return panels


def plot_result(result, names=None, *, title=None, file=None):
    """Columns of a Result against time, one panel per unit; returns the figure."""
    names = list(names) if names else list(result.names)
    for name in names:
        result[name]  # a KeyError naming the close columns for a wrong name
    panels = _panels_by_unit(result, names)
    fig, axes = plt.subplots(len(panels), 1, sharex=True, squeeze=False,
                             figsize=(7, 2.2 + 1.8 * len(panels)))
    for ax, (unit, group) in zip(axes[:, 0], panels.items()):
        for name in group:
            ax.plot(result.time, result[name], label=name)
        ax.set_ylabel(f"[{unit}]" if unit else "(no unit)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1, 0].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    if file:
        fig.savefig(file, dpi=120)
    return fig


def plot_summary(summary, *, parameters=None, metrics=None, file=None, box_below=8):
    """A sweep's summary (DataFrame or summary.csv): for every metric and parameter, the
    metric of the cases that ran against the parameter (a box per value when it takes fewer
    than box_below distinct values). Returns the figure."""
    import pandas as pd
    df = pd.read_csv(summary) if isinstance(summary, (str, os.PathLike)) else summary
    ok = df[df["status"] == "ok"] if "status" in df.columns else df
    layout = dict(getattr(df, "attrs", {}) or {})
    if isinstance(summary, (str, os.PathLike)):
        # sweep writes the names of the parameters and metrics beside summary.csv.
        sidecar = os.path.join(os.path.dirname(os.path.abspath(summary)), "sweep.json")
        if os.path.exists(sidecar):
            import json
            with open(sidecar) as f:
                layout.update(json.load(f))
    parameters = parameters or layout.get("parameters")
    metrics = metrics or layout.get("metrics")
    if not parameters or not metrics:
        raise ValueError("name the summary's parameter and metric columns (--parameters, "
                         "--metrics): there is no sweep.json beside it")
    fig, axes = plt.subplots(len(metrics), len(parameters), squeeze=False,
                             figsize=(3.6 * len(parameters) + 1, 2.8 * len(metrics) + 0.6))
    for i, metric in enumerate(metrics):
        for j, parameter in enumerate(parameters):
            ax = axes[i, j]
            values = np.unique(ok[parameter].to_numpy())
            if 1 < len(values) < box_below:
                groups = [ok[metric][ok[parameter] == v].dropna().to_numpy() for v in values]
                ax.boxplot(groups, labels=[f"{v:.4g}" for v in values])
            else:
                ax.scatter(ok[parameter], ok[metric], s=12)
            ax.set_xlabel(parameter)
            if j == 0:
                ax.set_ylabel(metric)
            ax.grid(True, alpha=0.3)
    failed = len(df) - len(ok)
    fig.suptitle(f"{len(ok)} cases" + (f" ({failed} failed, not shown)" if failed else ""))
    fig.tight_layout()
    if file:
        fig.savefig(file, dpi=120)
    return fig


def _is_summary(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return "status" in header and "case" in header


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python3 -m pneumo.plot",
        description="Plots a CSV pneumo wrote: a simulation's columns against time (one panel "
                    "per unit), or a sweep's summary.csv (each metric per parameter).")
    parser.add_argument("csv", help="a CSV from `pneumo simulate -o`, Result.to_csv or a sweep")
    parser.add_argument("--vars", help="columns to plot, comma-separated (default: all)")
    parser.add_argument("--model", help="the model file, for the variables' units")
    parser.add_argument("--parameters", help="a sweep's parameter columns, comma-separated")
    parser.add_argument("--metrics", help="a sweep's metric columns, comma-separated")
    parser.add_argument("--title", help="the figure's title")
    parser.add_argument("-o", "--output", required=True, help="the image file (.png, .pdf, .svg)")
    args = parser.parse_args(argv)
    split = (lambda s: [x.strip() for x in s.split(",") if x.strip()] if s else None)
    try:
        if _is_summary(args.csv):
            plot_summary(args.csv, parameters=split(args.parameters), metrics=split(args.metrics),
                         file=args.output)
        else:
            from .result import read_csv
            r = read_csv(args.csv)
            if args.model:
                from . import load
                r.units = {n: u for n, u in load(args.model).units().items() if n in r.names}
            plot_result(r, split(args.vars), title=args.title or os.path.basename(args.csv),
                        file=args.output)
    except (OSError, ValueError, KeyError) as e:
        print(f"{args.csv}: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
