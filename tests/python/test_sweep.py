"""pneumo.sweep on this machine's threads: cases, metrics, failures, files, resume, TOML."""

import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import pneumo
from conftest import TANK, tank_tau

VOLUMES = [1e-4, 1.5e-4, 2e-4]
P_START = [5e5, 6e5, 7e5, 8e5]


def p_at(t):
    return lambda r: float(np.interp(t, r.time, r["tank.p"]))


def test_grid_and_sample():
    cases = pneumo.grid(**{"a": [1, 2], "b": [3, 4, 5]})
    assert cases == [{"a": 1.0, "b": 3.0}, {"a": 1.0, "b": 4.0}, {"a": 1.0, "b": 5.0},
                     {"a": 2.0, "b": 3.0}, {"a": 2.0, "b": 4.0}, {"a": 2.0, "b": 5.0}]
    s = pneumo.sample(50, seed=7, a=(1.0, 2.0), b={"normal": [0, 1]},
                      c={"loguniform": [1e-3, 1e-1]}, d={"choice": [1, 2]})
    assert s == pneumo.sample(50, seed=7, a=(1.0, 2.0), b={"normal": [0, 1]},
                              c={"loguniform": [1e-3, 1e-1]}, d={"choice": [1, 2]})
    assert s != pneumo.sample(50, seed=8, a=(1.0, 2.0), b={"normal": [0, 1]},
                              c={"loguniform": [1e-3, 1e-1]}, d={"choice": [1, 2]})
    assert all(1 <= c["a"] <= 2 and 1e-3 <= c["c"] <= 1e-1 and c["d"] in (1, 2) for c in s)


def test_sweep_gives_each_cases_simulation_and_the_closed_form(tank):
    cases = pneumo.grid(**{"tank.V": VOLUMES})
    df = pneumo.sweep(TANK, cases, stop=0.1, vars=["tank.p"], interval=0.01, rtol=1e-8,
                      metrics={"p_01": lambda r: r["tank.p"][-1]}, progress=False)
    assert list(df.columns) == ["case", "tank.V", "p_01", "status", "error", "seconds"]
    assert (df["status"] == "ok").all() and list(df["case"]) == [0, 1, 2]
    for k, v in enumerate(VOLUMES):
        alone = tank.simulate(stop=0.1, interval=0.01, rtol=1e-8, vars=["tank.p"],
                              set={"tank.V": v})
        assert df["p_01"][k] == alone["tank.p"][-1]
        # Choked blow-down (t = 0.1 s < 0.144 s): p = 6e5 exp(-t / tau(V)).
        assert abs(df["p_01"][k] / (6e5 * np.exp(-0.1 / tank_tau(v))) - 1) < 1e-6


def test_a_failing_case_is_recorded_and_the_sweep_goes_on(tank, capsys):
    cases = [{"tank.V": 1e-4}, {"tank.V": -1.0}, {"tank.V": 2e-4}]
    df = pneumo.sweep(tank, cases, stop=0.05, vars=["tank.p"],
                      metrics={"p_end": lambda r: r["tank.p"][-1],
                               "bad": lambda r: 1 / 0 if r["tank.p"][0] < 0 else 0.0},
                      progress=True)
    # The progress bar on stderr: cases done of all, the failed ones.
    bar = capsys.readouterr().err
    assert "3/3" in bar and "failed=1" in bar
    assert list(df["status"]) == ["ok", "failed", "ok"]
    assert "model error" in df["error"][1] and df["error"][0] == df["error"][2] == ""
    assert np.isnan(df["p_end"][1]) and df["p_end"][2] > df["p_end"][0]
    df = pneumo.sweep(tank, cases[:1], stop=0.05, vars=["tank.p"],
                      metrics={"broken": lambda r: r["nothing"]}, progress=False)
    assert df["status"][0] == "failed" and "metric 'broken'" in df["error"][0]


def test_outdir_and_resume_after_an_interruption(tmp_path, tank):
    cases = pneumo.grid(**{"tank.V": VOLUMES, "tank.p_start": P_START})
    assert len(cases) == 12
    out = tmp_path / "sweep"
    calls = []

    def interrupting(r):
        calls.append(1)
        if len(calls) == 6:
            raise KeyboardInterrupt  # as Ctrl-C would, in the middle of the sweep
        return r["tank.p"][-1]

    with pytest.raises(KeyboardInterrupt):
        pneumo.sweep(tank, cases, stop=0.1, vars=["tank.p"], metrics={"p_end": interrupting},
                     outdir=out, workers=1, progress=False)
    records = sorted(os.listdir(out / "cases"))
    assert records == [f"{k:06d}.{ext}" for k in range(5) for ext in ("csv", "json")]
    assert len(pd.read_csv(out / "summary.csv")) == 5

    ran = []

    def counting(r):
        ran.append(1)
        return r["tank.p"][-1]

    # The same metric name: only cases 5 to 11 have no record yet.
    df = pneumo.sweep(tank, cases, stop=0.1, vars=["tank.p"], metrics={"p_end": counting},
                      outdir=out, workers=2, progress=False)
    assert len(ran) == 7
    whole = pneumo.sweep(tank, cases, stop=0.1, vars=["tank.p"],
                         metrics={"p_end": lambda r: r["tank.p"][-1]}, progress=False)
    assert df.drop(columns="seconds").equals(whole.drop(columns="seconds"))
    summary = pd.read_csv(out / "summary.csv", float_precision="round_trip")
    assert len(summary) == 12 and (summary["status"] == "ok").all()
    assert np.array_equal(summary["p_end"].to_numpy(), whole["p_end"].to_numpy())
    # Each case's columns, read back, are the run's doubles.
    r7 = pneumo.read_csv(out / "cases" / "000007.csv")
    alone = tank.simulate(stop=0.1, vars=["tank.p"], set=cases[7])
    assert np.array_equal(r7["tank.p"], alone["tank.p"]) and np.array_equal(r7.time, alone.time)
    assert not [f for f in os.listdir(out / "cases") if f.endswith(".part")]
    # A third run finds everything done.
    ran.clear()
    pneumo.sweep(tank, cases, stop=0.1, vars=["tank.p"], metrics={"p_end": counting},
                 outdir=out, progress=False)
    assert ran == []


SPEC = """
model = "{model}"
stop = 0.3
interval = 0.01
vars = ["orifice.m_flow"]

[parameters]
"tank.V" = [1e-4, 2e-4]
"tank.p_start" = {{range = [5e5, 7e5], steps = 3}}

[metrics]
drop_max = {{max = "|tank.p - 101325|", window = [0.1, 0.3]}}
p_mean = {{mean = "tank.p"}}
"""


def test_command_runs_a_toml_spec(tmp_path, tank):
    spec = tmp_path / "tank.toml"
    spec.write_text(SPEC.format(model=os.path.relpath(TANK, tmp_path)))
    done = subprocess.run([sys.executable, "-m", "pneumo.sweep", str(spec), "-o",
                           str(tmp_path / "out"), "--no-progress"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    summary = pd.read_csv(tmp_path / "out" / "summary.csv", float_precision="round_trip")
    assert len(summary) == 6 and (summary["status"] == "ok").all()
    for _, row in summary.iterrows():
        r = tank.simulate(stop=0.3, interval=0.01, vars=["tank.p"],
                          set={"tank.V": row["tank.V"], "tank.p_start": row["tank.p_start"]})
        window = (r.time >= 0.1) & (r.time <= 0.3)
        assert row["drop_max"] == np.max(np.abs(r["tank.p"][window] - 101325))
        assert row["p_mean"] == np.mean(r["tank.p"])
    assert sorted(summary["tank.p_start"].unique()) == [5e5, 6e5, 7e5]
    assert json.loads((tmp_path / "out" / "sweep.json").read_text())["metrics"] == \
        ["drop_max", "p_mean"]


def test_command_reports_a_bad_spec(tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text('stop = 1\n[parameters]\n"tank.V" = [1e-4]\n')
    done = subprocess.run([sys.executable, "-m", "pneumo.sweep", str(spec), "--no-progress"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 1 and "no 'model'" in done.stderr
    spec.write_text('model = "Nowhere.mo"\nstop = 1\n')
    done = subprocess.run([sys.executable, "-m", "pneumo.sweep", str(spec), "--no-progress"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 1 and "Nowhere.mo" in done.stderr
