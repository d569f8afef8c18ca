"""Plots: a result with one panel per unit, the command on the CLI's CSV and on a sweep."""

import subprocess
import sys

import pytest

import pneumo
from conftest import TANK, run_cli

PNG = b"\x89PNG\r\n\x1a\n"


def test_result_plot_has_one_panel_per_unit(tmp_path, tank):
    r = tank.simulate(stop=0.5, vars=["tank.p", "orifice.m_flow", "orifice.dp"])
    fig = r.plot(["tank.p", "orifice.m_flow", "orifice.dp"], file=tmp_path / "r.png")
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["[Pa]", "[kg/s]"]
    assert [len(ax.lines) for ax in fig.axes] == [2, 1]
    assert (tmp_path / "r.png").read_bytes().startswith(PNG)
    with pytest.raises(KeyError, match="tank.p"):
        r.plot(["tank.pp"])


def test_command_plots_the_cli_csv_and_a_sweep(tmp_path, tank):
    csv = tmp_path / "out.csv"
    run_cli("simulate", TANK, "--stop", "0.5", "-o", str(csv))
    done = subprocess.run([sys.executable, "-m", "pneumo.plot", str(csv), "--vars",
                           "tank.p,orifice.m_flow", "--model", TANK, "-o",
                           str(tmp_path / "fig.png")], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "fig.png").read_bytes().startswith(PNG)
    done = subprocess.run([sys.executable, "-m", "pneumo.plot", str(csv), "--vars", "nothing",
                           "-o", str(tmp_path / "no.png")], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 1 and "nothing" in done.stderr
    assert not (tmp_path / "no.png").exists()

    cases = pneumo.grid(**{"tank.V": [1e-4, 2e-4], "tank.p_start": [5e5, 6e5, 7e5]})
    pneumo.sweep(tank, cases, stop=0.2, vars=["tank.p"], outdir=tmp_path / "sweep",
                 metrics={"p_end": lambda r: r["tank.p"][-1]}, progress=False)
    done = subprocess.run([sys.executable, "-m", "pneumo.plot",
                           str(tmp_path / "sweep" / "summary.csv"), "-o",
                           str(tmp_path / "sweep.png")], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "sweep.png").read_bytes().startswith(PNG)
    fig = pneumo.plot.plot_summary(tmp_path / "sweep" / "summary.csv")
    assert [ax.get_xlabel() for ax in fig.axes] == ["tank.V", "tank.p_start"]
