"""Shared pieces of the Python tests: where the sources and the pneumo binary are, and the
CLI's CSV read as doubles. ctest sets PYTHONPATH, PNEUMO_EXE and PNEUMO_SOURCE_DIR
(tests/python/CMakeLists.txt)."""

import os
import subprocess

import numpy as np
import pytest

SOURCE_DIR = os.environ.get("PNEUMO_SOURCE_DIR",
                            os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
PNEUMO_EXE = os.environ.get("PNEUMO_EXE", os.path.join(SOURCE_DIR, "build", "engine", "cli",
                                                        "pneumo"))
TANK = os.path.join(SOURCE_DIR, "examples", "tank", "TankDischarge.mo")
TANK_CHARGE = os.path.join(SOURCE_DIR, "examples", "tank", "TankCharge.mo")


def tank_tau(volume):
    """The choked blow-down's time constant of TankDischarge (docs/tank-analytic.md):
    tau = V / (R T C rho0 sqrt(T0 / T)) with T = T0."""
    R, T, C, rho0 = 287.05, 293.15, 4e-9, 1.185
    return volume / (R * T * C * rho0)


def run_cli(*args, cwd=None):
    done = subprocess.run([PNEUMO_EXE, *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    return done


def read_cli_csv(path):
    """The CLI's CSV as (names, columns): every field parsed as the double it denotes."""
    with open(path) as f:
        names = f.readline().strip().split(",")
        rows = [[float(x) for x in line.split(",")] for line in f if line.strip()]
    data = np.array(rows, dtype=np.float64)
    return names, {n: data[:, k] for k, n in enumerate(names)}


@pytest.fixture(scope="session")
def tank():
    import pneumo
    return pneumo.load(TANK)
