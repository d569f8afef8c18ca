"""The module pneumo: loading, inspection, simulation against the CLI and the closed form,
threads, errors, code generation and optimisation."""

import math
import os
import pickle
import threading
import time

import numpy as np
import pytest

import pneumo
from conftest import SOURCE_DIR, TANK, TANK_CHARGE, read_cli_csv, run_cli, tank_tau


def same_bits(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


def test_parameters_and_variables(tank):
    p = tank.parameters
    assert p["tank.V"].value == 1e-4 and p["tank.V"].unit == "m3"
    assert p["tank.p_start"].value == 6e5
    assert tank.variables["tank.p"].kind == "state"
    assert tank.variables["tank.p"].unit == "Pa"
    assert tank.name == "TankDischarge"


def test_check_reports_the_structure(tank):
    report = tank.check()
    assert report["equations"] == report["unknowns"]
    assert report["states"] == 1 and report["state_names"] == ["tank.p"]


@pytest.mark.parametrize("model,cli_args,kwargs", [
    (TANK, ["--stop", "1", "--interval", "0.001", "--vars", "tank.p,orifice.m_flow"],
     dict(stop=1, interval=0.001, vars=["tank.p", "orifice.m_flow"])),
    (TANK_CHARGE, ["--set", "supply.p=7e5", "--rtol", "1e-8", "--vars", "tank.p"],
     dict(set={"supply.p": 7e5}, rtol=1e-8, vars=["tank.p"])),
    # State events (the ball's bounces) and every variable as a column.
    (os.path.join(SOURCE_DIR, "examples", "events", "BouncingBall.mo"), [], {}),
    # The deployed runtime's fixed-step integrator (--solver sdirk2 --step).
    (TANK, ["--stop", "0.5", "--solver", "sdirk2", "--step", "1e-3", "--vars", "tank.p"],
     dict(stop=0.5, solver="sdirk2", step=1e-3, vars=["tank.p"])),
])
def test_results_equal_the_cli_bit_for_bit(tmp_path, model, cli_args, kwargs):
    out = tmp_path / "cli.csv"
    run_cli("simulate", model, *cli_args, "-o", str(out))
    names, cli = read_cli_csv(out)
    r = pneumo.load(model).simulate(**kwargs)
    assert ["time"] + r.names == names
    assert same_bits(r.time, cli["time"])
    for n in r.names:
        assert same_bits(r[n], cli[n]), n


def test_fixed_step_solver_takes_the_steps_asked_and_stays_near_ida(tank):
    fixed = tank.simulate(stop=0.14, interval=0.01, solver="sdirk2", step=1e-3, vars=["tank.p"])
    expected = 6e5 * np.exp(-fixed.time / tank_tau(1e-4))
    assert fixed.stats["steps"] == 140
    assert np.max(np.abs(fixed["tank.p"] / expected - 1)) < 1e-3
    with pytest.raises(ValueError, match="solver is 'ida', 'sdirk2'"):
        tank.simulate(stop=0.1, solver="rk4")


def test_tank_follows_the_closed_form_while_choked(tank):
    # Choked until p = pa / b = 337750 Pa at t = 0.144 s: p = p0 exp(-t / tau).
    r = tank.simulate(stop=0.14, interval=0.01, rtol=1e-8, vars=["tank.p"])
    expected = 6e5 * np.exp(-r.time / tank_tau(1e-4))
    assert np.max(np.abs(r["tank.p"] / expected - 1)) < 1e-6


def test_columns_are_numpy_arrays_owning_the_engine_buffers(tank):
    r = tank.simulate(stop=0.5, vars=["tank.p", "orifice.m_flow"])
    p = r["tank.p"]
    assert isinstance(p, np.ndarray) and p.dtype == np.float64 and p.flags.c_contiguous
    # The array views a buffer kept alive by a capsule (the moved std::vector), not a copy.
    assert not p.flags.owndata and type(p.base).__name__ == "PyCapsule"
    assert len(p) == len(r.time) == r.stats["rows"]
    df = r.to_pandas()
    assert list(df.columns) == ["time", "tank.p", "orifice.m_flow"]
    assert same_bits(df["tank.p"].to_numpy(), p)


def test_solver_statistics(tank):
    r = tank.simulate(stop=1, vars=["tank.p"])
    s = r.stats
    assert s["steps"] > 10 and s["residual_evaluations"] >= s["steps"]
    assert s["rows"] == 1001 and s["stop"] == 1 and s["rtol"] == 1e-6
    assert s["simulate_ms"] > 0


def test_set_is_for_one_run_and_set_parameter_for_all(tank):
    fixed = tank.simulate(stop=0.1, vars=["tank.p"])
    bigger = tank.simulate(stop=0.1, vars=["tank.p"], set={"tank.V": 2e-4})
    assert bigger["tank.p"][-1] > fixed["tank.p"][-1]
    assert same_bits(tank.simulate(stop=0.1, vars=["tank.p"])["tank.p"], fixed["tank.p"])
    m = pneumo.load(TANK)
    m.set_parameter("tank.V", 2e-4)
    assert m.parameter("tank.V") == 2e-4
    assert same_bits(m.simulate(stop=0.1, vars=["tank.p"])["tank.p"], bigger["tank.p"])
    # A Model pickles as its load arguments and its set_parameter values.
    copy = pickle.loads(pickle.dumps(m))
    assert copy.parameter("tank.V") == 2e-4


def test_two_threads_simulate_at_once(tank):
    # 500 001 rows: a run of some 0.2 s. Each thread notes when its run starts and ends, and
    # this thread counts while they run: with the GIL held through a run, neither the other
    # run nor this Python loop could go on during it.
    options = dict(stop=1, interval=2e-6, vars=["tank.p"])
    serial = tank.simulate(**options)
    barrier = threading.Barrier(3)
    spans, results = [None, None], [None, None]

    def run(k):
        barrier.wait()
        began = time.perf_counter()
        results[k] = tank.simulate(**options)
        spans[k] = (began, time.perf_counter())

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    barrier.wait()
    ticks = []
    while any(t.is_alive() for t in threads):
        ticks.append(time.perf_counter())
    for t in threads:
        t.join(timeout=60)
    assert max(s[0] for s in spans) < min(s[1] for s in spans), spans
    inside = [t for t in ticks if max(s[0] for s in spans) < t < min(s[1] for s in spans)]
    assert len(inside) > 100
    for r in results:
        assert same_bits(r["tank.p"], serial["tank.p"])


def test_bad_model_raises_model_error_with_its_location():
    text = "model Bad\n  Real x(start = 1);\nequation\n  der(x) = -y;\nend Bad;\n"
    with pytest.raises(pneumo.ModelError) as info:
        pneumo.load_string(text, "bad.mo")
    e = info.value
    assert e.kind == "model" and e.file == "bad.mo" and e.line == 4 and e.column > 0
    assert "y" in e.message
    assert str(e).startswith(f"bad.mo:4:{e.column}: error:")


def test_bad_file_and_bad_values_raise_model_error(tmp_path, tank):
    bad = tmp_path / "Syntax.mo"
    bad.write_text("model Syntax\n  Real x(;\nend Syntax;\n")
    with pytest.raises(pneumo.ModelError) as info:
        pneumo.load(bad)
    assert info.value.file.endswith("Syntax.mo") and info.value.line == 2
    with pytest.raises(pneumo.ModelError) as info:
        tank.simulate(stop=0.1, set={"tank.Vx": 1.0})
    assert info.value.kind == "parameter" and "tank.Vx" in info.value.message
    with pytest.raises(pneumo.ModelError) as info:
        tank.simulate(stop=0.1, vars=["tank.q"])
    assert info.value.kind == "option"
    m = pneumo.load(TANK)
    with pytest.raises(pneumo.ModelError) as info:
        m.set_parameter("tank.p_start", -5)
    e = info.value
    assert e.kind == "parameter" and e.instance_path == "tank.p_start"
    assert e.file.endswith("PartialLumpedVolume.mo") and e.line > 0 and "minimum" in e.message
    assert m.parameter("tank.p_start") == 6e5
    with pytest.raises(pneumo.ModelError) as info:
        pneumo.load(tmp_path / "missing.mo")
    assert info.value.kind == "io"


def test_codegen_writes_the_cli_files(tmp_path, tank):
    out = tank.codegen(tmp_path / "tank", step=1e-3)
    assert out["name"] == "tank" and out["step"] == 1e-3 and out["fmu"] is None
    run_cli("codegen", TANK, "--step", "1e-3", "-o", str(tmp_path / "cli" / "tank"))
    for f in out["files"]:
        ours = (tmp_path / "tank" / f).read_bytes()
        cli = (tmp_path / "cli" / "tank" / f).read_bytes()
        if not f.endswith(".cpp") and not f.endswith(".h"):
            continue
        # The files name their output folder; the equations are the same text.
        assert ours.replace(str(tmp_path / "tank").encode(), b"") == \
            cli.replace(str(tmp_path / "cli" / "tank").encode(), b""), f


def test_optimize_double_integrator_closed_form():
    # min integral of u^2, x(0) = v(0) = 0, x(1) = 1, v(1) = 0: u = 6 - 12 t, J = 12.
    m = pneumo.load(os.path.join(SOURCE_DIR, "examples", "optim", "DoubleIntegrator.mo"))
    out = m.optimize(intervals=20)
    assert "succeeded" in out["status"].lower() or "optimal" in out["status"].lower(), out["status"]
    assert math.isclose(out["objective"], 12.0, rel_tol=1e-6)
    t = out["trajectory"].time
    x = out["trajectory"]["x"]
    assert np.max(np.abs(x - (3 * t**2 - 2 * t**3))) < 1e-6


# Linearisation and Bode from Python: the lag T y' + y = k u of examples/control/FirstOrderLag.mo
# (k = 2, T = 0.5) about the gain k as input: A = -1/T, B = u/T = 2, C = 1, D = 0; at the corner
# 1/(2 pi T) the magnitude is 3.0103 dB below the low-frequency one and the phase -45 degrees.
def test_linearize_and_bode_of_the_lag(tmp_path):
    m = pneumo.load(os.path.join(SOURCE_DIR, "examples/control/FirstOrderLag.mo"))
    lin = m.linearize(inputs=["lag.k"], outputs=["lag.y"])
    assert lin.states and lin.inputs == ["lag.k"] and lin.outputs == ["lag.y"]
    assert lin.A.shape == (1, 1) and lin.B.shape == (1, 1)
    assert lin.A[0, 0] == pytest.approx(-2.0, abs=1e-12)
    assert lin.B[0, 0] == pytest.approx(2.0, abs=1e-12)
    assert lin.C[0, 0] == pytest.approx(1.0, abs=1e-12)
    assert lin.D[0, 0] == pytest.approx(0.0, abs=1e-12)
    corner = 1 / (2 * math.pi * 0.5)
    b = pneumo.bode(lin, from_hz=1e-4, to_hz=corner, points=2)
    assert list(b.columns) == ["hz", "magnitude_db", "phase_deg"]
    assert b["magnitude_db"].iloc[0] == pytest.approx(0.0, abs=1e-6)
    assert b["magnitude_db"].iloc[-1] == pytest.approx(-10 * math.log10(2.0), abs=1e-9)
    assert b["phase_deg"].iloc[-1] == pytest.approx(-45.0, abs=1e-9)
    # LIN.json round trip, and the same response from the file as `pneumo bode` reads it.
    path = tmp_path / "lin.json"
    path.write_text(lin.to_json())
    back = pneumo.read_linear_model(path)
    assert same_bits(back.A, lin.A) and same_bits(back.B, lin.B)
    assert same_bits(pneumo.bode(path)["magnitude_db"], pneumo.bode(lin)["magnitude_db"])
    with pytest.raises(ValueError, match="no input 'u'"):
        pneumo.bode(lin, input="u")
    with pytest.raises(pneumo.ModelError):
        pneumo.read_linear_model(tmp_path / "none.json")


LAG_TEXT = """
model Lag
  parameter Real k(min = 0) = 1;
  parameter Real T(min = 0.01, max = 10) = 1;
  input Real u(start = 0);
  Real y(start = 0, fixed = true);
equation
  T*der(y) + y = k*u;
end Lag;
"""


def test_fit_of_the_lag_by_both_methods(tmp_path):
    # A unit step from t = 0: y = k (1 - exp(-t/T)) with k = 2, T = 0.5, noise 0.01 (seeded).
    import numpy
    model = tmp_path / "Lag.mo"
    model.write_text(LAG_TEXT)
    t = numpy.linspace(0.0, 3.0, 31)
    rng = numpy.random.default_rng(4)
    y = 2.0 * (1 - numpy.exp(-t / 0.5)) + rng.normal(0.0, 0.01, t.size)
    data = tmp_path / "lag.csv"
    data.write_text("time,u,y\n" + "".join(f"{a!r},1,{b!r}\n" for a, b in zip(t, y)))
    c = pneumo.fit(model, data, ["k", "T"])
    s = pneumo.fit(model, data, ["k", "T"], method="shooting")
    assert c["method"] == "collocation" and s["method"] == "shooting"
    assert c["converged"] and s["converged"]
    for name, truth in (("k", 2.0), ("T", 0.5)):
        p = c["parameters"][name]
        assert abs(p["value"] - truth) < 2 * p["stderr"]
        assert p["value"] == pytest.approx(s["parameters"][name]["value"], abs=0.01 * p["stderr"])
    assert c["correlation"].shape == (2, 2)
    assert c["points"] == 31 and len(c["series"]) == 1
    assert c["residual_rms"]["y"] == pytest.approx(0.01, rel=0.4)
    with pytest.raises(pneumo.ModelError, match="names no variable"):
        bad = tmp_path / "bad.csv"
        bad.write_text("time,u,yy\n0,1,0\n0.1,1,0.3\n0.2,1,0.6\n")
        pneumo.fit(model, bad, ["k"])
