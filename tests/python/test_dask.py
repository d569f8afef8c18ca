"""pneumo.sweep on a local Dask cluster of two worker processes (on 127.0.0.1, started here):
the serial results, one model per worker, a worker killed mid-sweep."""

import faulthandler
import os
import signal
import sys
import time

import cloudpickle
import numpy as np
import pytest
from distributed import Client, LocalCluster

import pneumo
from conftest import TANK

# Whatever happens, this file ends: a hung cluster dumps the stacks and exits.
faulthandler.dump_traceback_later(240, exit=True)
# The metrics below are defined here; the workers cannot import this file, so send them whole.
cloudpickle.register_pickle_by_value(sys.modules[__name__])

CASES = pneumo.grid(**{"tank.V": [1e-4, 1.5e-4, 2e-4], "tank.p_start": [5e5, 6e5, 7e5, 8e5]})
OPTIONS = dict(stop=0.3, vars=["tank.p", "orifice.m_flow"], interval=0.005)


def p_end(r):
    return r["tank.p"][-1]


def flow_max(r):
    return float(np.max(r["orifice.m_flow"]))


def slow_p_end(r):
    # Long enough that a case is running on each worker when the test kills one.
    time.sleep(0.25)
    return r["tank.p"][-1]


METRICS = {"p_end": p_end, "flow_max": flow_max,
           "drop": pneumo.sweep.Metric("max", "|tank.p - 101325|", window=(0.1, 0.3))}


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, death_timeout=60, silence_logs=40) as cluster, \
            Client(cluster, timeout=60) as c:
        c.wait_for_workers(2, timeout=60)
        yield c


@pytest.fixture(scope="module")
def serial():
    return pneumo.sweep(TANK, CASES, metrics=METRICS, progress=False, **OPTIONS)


def test_twelve_cases_on_two_workers_equal_the_serial_run(client, serial, tmp_path):
    assert len(CASES) == 12 and (serial["status"] == "ok").all()
    df = pneumo.sweep(TANK, CASES, metrics=METRICS, client=client, progress=False,
                      outdir=tmp_path / "out", **OPTIONS)
    assert df.drop(columns="seconds").equals(serial.drop(columns="seconds"))
    # Each worker process loaded and compiled the model once for all its cases.
    loaded = client.run(lambda: len(sys.modules["pneumo.sweep"]._models))
    assert sorted(loaded.values()) == [1, 1], loaded
    # The results travelled back whole.
    r = pneumo.read_csv(tmp_path / "out" / "cases" / "000011.csv")
    alone = pneumo.load(TANK).simulate(set=CASES[11], **OPTIONS)
    assert np.array_equal(r["orifice.m_flow"], alone["orifice.m_flow"])


def test_a_worker_killed_mid_sweep_loses_no_case(client, serial):
    killed = []

    def kill_a_busy_worker(record):
        if killed:
            return
        busy = [addr for addr, keys in client.processing().items() if keys]
        pids = client.run(os.getpid)
        victim = pids[busy[0] if busy else next(iter(pids))]
        os.kill(victim, signal.SIGKILL)
        killed.append(victim)

    df = pneumo.sweep(TANK, CASES, metrics={**METRICS, "p_end": slow_p_end}, client=client,
                      progress=False, on_case=kill_a_busy_worker, **OPTIONS)
    assert killed and killed[0] not in client.run(os.getpid).values()
    assert (df["status"] == "ok").all(), df["error"].tolist()
    assert df.drop(columns="seconds").equals(serial.drop(columns="seconds"))
