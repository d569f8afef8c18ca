"""Measurements of bench/cases/python-sweeps: the Python module and pneumo.sweep, as ratios
against baselines measured in the same run. Prints the driver's records on standard output, one
a line, tab-separated (bench/lib/result_json.py): "row TABLE KEY=VALUE ...", "ratio NAME VALUE
BASELINE", "note TEXT", and "status disagree" when the module's values differ from the CLI's.

1. overhead: per-case overhead of a sweep beyond the simulation: N short tank cases through
   pneumo.sweep on one thread without Dask and on a one-worker local Dask cluster (sweep's
   default batching of cases into tasks, and one case per task), minus the same N simulations
   called directly in a loop, divided by N;
2. throughput: a sweep of knee-rig cases of about 0.25 s each on two local Dask workers against
   one worker;
3. rig: the EPSMC knee rig through the module against `pneumo simulate` (the run's own
   simulate_ms on both sides, and the wall time of load + run + CSV against the CLI process).

usage: PYTHONPATH=BUILD/python /usr/bin/python3 bench/lib/python_sweeps.py BUILD_DIR
       [--cases N] [--throughput-cases N] [--repeats R] [--rig-stop S]
"""

import argparse
import os
import re
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TANK = os.path.join(ROOT, "examples", "tank", "TankDischarge.mo")
KNEE = os.path.join(ROOT, "models", "KneeRig", "KneeRigEPSMC.mo")


def emit(kind, *fields):
    print("\t".join([kind] + [str(f) for f in fields]), flush=True)


def row(table, **cells):
    emit("row", table, *(f"{k.replace('__', '/')}={v}" for k, v in cells.items()))


def g(x, digits=4):
    return f"{x:.{digits}g}"


def local_client(workers):
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=None, silence_logs=40)
    client = Client(cluster, timeout=60)
    client.wait_for_workers(workers, timeout=60)
    return cluster, client


def overhead(n, repeats):
    import pneumo
    m = pneumo.load(TANK)
    cases = pneumo.sample(n, seed=1, **{"tank.V": (1e-4, 2e-4)})
    options = dict(stop=0.02, interval=0.001, vars=["tank.p"])
    metrics = {"p_end": lambda r: r["tank.p"][-1]}

    def direct():
        began = time.perf_counter()
        for c in cases:
            metrics["p_end"](m.simulate(set=c, **options))
        return time.perf_counter() - began

    def threads():
        began = time.perf_counter()
        pneumo.sweep(m, cases, metrics=metrics, workers=1, progress=False, **options)
        return time.perf_counter() - began

    cluster, client = local_client(1)
    try:
        pneumo.sweep(m, cases[:4], metrics=metrics, client=client, progress=False, **options)

        def dask(batch=None):
            began = time.perf_counter()
            pneumo.sweep(m, cases, metrics=metrics, client=client, progress=False, batch=batch,
                         **options)
            return time.perf_counter() - began

        base = min(direct() for _ in range(repeats))
        on_threads = min(threads() for _ in range(repeats))
        on_dask = min(dask() for _ in range(repeats))
        one_per_task = min(dask(1) for _ in range(repeats))
    finally:
        client.close()
        cluster.close()
    emit("note", f"overhead: {n} cases of examples/tank/TankDischarge.mo (0.02 s, tank.V "
         f"sampled), {base / n * 1e3:.3g} ms of simulation each; the best of {repeats} runs of "
         "each way; overhead_ms_per_case = (sweep's time - the direct loop's) / cases; goal "
         "below 5 ms on one Dask worker with batching.")
    for way, total in (("direct loop (baseline)", base), ("sweep, one thread, no Dask", on_threads),
                       ("sweep, one Dask worker, batched", on_dask),
                       ("sweep, one Dask worker, one case per task", one_per_task)):
        row("overhead", way=way, cases=n, total_s=g(total),
            overhead_ms_per_case="-" if total is base else g((total - base) / n * 1e3, 3),
            over_direct=g(total / base, 3))
    emit("ratio", f"sweep of {n} tank cases, one Dask worker (batched) / direct loop",
         g(on_dask / base, 3), "the same simulations called in a loop")
    emit("ratio", f"sweep of {n} tank cases, one thread / direct loop", g(on_threads / base, 3),
         "the same simulations called in a loop")


def throughput(n, repeats):
    import pneumo
    m = pneumo.load(KNEE)
    # About 0.25 s of computing per case: as much of the knee rig's run as takes that long.
    per_second = min(m.simulate(stop=1.0, vars=["theta_deg"]).stats["simulate_ms"]
                     for _ in range(2)) / 1e3
    stop = min(20.0, round(0.25 / per_second, 2))
    alone = min(m.simulate(stop=stop, vars=["theta_deg"]).stats["simulate_ms"]
                for _ in range(2))
    gains = [p for p, info in m.parameters.items() if info.settable and info.value > 0]
    name = gains[0]
    value = m.parameters[name].value
    cases = [{name: value * (1 + 1e-3 * k)} for k in range(n)]
    options = dict(stop=stop, vars=["theta_deg", "theta_d_deg"])
    metrics = {"err_max": pneumo.sweep.Metric("max", "|theta_deg - theta_d_deg|")}
    times, cores = {}, {}
    for workers in (1, 2):
        cluster, client = local_client(workers)
        try:
            pneumo.sweep(m, cases[:workers], metrics=metrics, client=client, progress=False,
                         **options)
            best = float("inf")
            for _ in range(repeats):
                cpu = sum(client.run(time.process_time).values())
                began = time.perf_counter()
                df = pneumo.sweep(m, cases, metrics=metrics, client=client, progress=False,
                                  **options)
                wall = time.perf_counter() - began
                if wall < best:
                    # The CPU the workers got per second: on a busy machine, fewer cores
                    # than workers, which bounds the ratio below.
                    best, cores[workers] = wall, (sum(client.run(time.process_time).values())
                                                  - cpu) / wall
                if not (df["status"] == "ok").all():
                    raise RuntimeError(f"sweep cases failed: {df['error'].tolist()}")
            times[workers] = best
        finally:
            client.close()
            cluster.close()
    emit("note", f"throughput: {n} cases of models/KneeRig/KneeRigEPSMC.mo for {stop:g} s "
         f"({alone:.0f} ms of simulate_ms each alone), varying {name}; the best of {repeats} "
         "sweeps on a local Dask cluster of one and of two worker processes; cores_used = the "
         "workers' CPU time during the sweep / its wall time, which bounds the speed-up on a "
         f"loaded machine ({os.cpu_count()} cores); goal: speed-up at least 1.8.")
    for workers in (1, 2):
        row("throughput", workers=workers, cases=n, wall_s=g(times[workers]),
            cases_per_s=g(n / times[workers], 3), cores_used=g(cores[workers], 3),
            speed_up="-" if workers == 1 else g(times[1] / times[2], 3))
    emit("ratio", f"sweep of {n} knee cases: two Dask workers / one", g(times[2] / times[1], 3),
         "one Dask worker")


def rig(build, repeats, stop):
    import pneumo
    exe = os.path.join(build, "engine", "cli", "pneumo")
    work = os.path.join(build, "bench-run", "python-sweeps")
    os.makedirs(work, exist_ok=True)
    out = os.path.join(work, "knee.csv")
    cli_sim, cli_wall, mod_sim, mod_wall = [], [], [], []
    for _ in range(repeats):
        began = time.perf_counter()
        done = subprocess.run([exe, "simulate", KNEE, "--stop", f"{stop:g}", "--vars",
                               "theta_deg,theta_d_deg", "-o", out, "--stats"],
                              capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"pneumo simulate failed: {done.stderr}")
        cli_wall.append(time.perf_counter() - began)
        cli_sim.append(float(re.search(r"simulate_ms=([0-9.]+)", done.stderr).group(1)))
        began = time.perf_counter()
        m = pneumo.load(KNEE)
        r = m.simulate(stop=stop, vars=["theta_deg", "theta_d_deg"])
        r.to_csv(os.path.join(work, "knee_module.csv"))
        mod_wall.append(time.perf_counter() - began)
        mod_sim.append(r.stats["simulate_ms"])
    with open(out) as f:
        header = f.readline().strip().split(",")
        rows = [[float(x) for x in line.split(",")] for line in f]
    same = header == ["time"] + r.names and all(
        [row_[0] for row_ in rows] == list(r.time) if k == 0 else
        [row_[k] for row_ in rows] == list(r[header[k]]) for k in range(len(header)))
    emit("note", f"rig: models/KneeRig/KneeRigEPSMC.mo for {stop:g} s, pneumo simulate MODEL "
         f"--stop {stop:g} --vars theta_deg,theta_d_deg -o FILE --stats against pneumo.load + "
         f"simulate + to_csv in one Python process; the best of {repeats} runs of each, "
         "alternating; simulate_ms is the run's own figure on both sides, wall_s the CLI "
         "process against load + run + CSV. Goal: module / CLI at most 1.05 in simulate_ms.")
    row("rig", side="CLI (baseline)", simulate_ms=g(min(cli_sim)), wall_s=g(min(cli_wall)),
        rows=len(rows), same_values="-")
    row("rig", side="module", simulate_ms=g(min(mod_sim)), wall_s=g(min(mod_wall)),
        rows=len(r.time), same_values="bit for bit" if same else "NO")
    emit("ratio", f"KneeRigEPSMC {stop:g} s, simulate_ms: module / CLI",
         g(min(mod_sim) / min(cli_sim), 3), "pneumo simulate (CLI)")
    emit("ratio", f"KneeRigEPSMC {stop:g} s, wall: module (load + run + CSV) / CLI process",
         g(min(mod_wall) / min(cli_wall), 3), "pneumo simulate (CLI)")
    if not same:
        emit("note", "DISAGREEMENT: the module's values differ from the CLI's CSV.")
        emit("status", "disagree")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("build")
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--throughput-cases", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rig-stop", type=float, default=20.0)
    args = parser.parse_args()
    overhead(args.cases, args.repeats)
    throughput(args.throughput_cases, args.repeats)
    rig(os.path.abspath(args.build), args.repeats, args.rig_stop)
    return 0


if __name__ == "__main__":
    sys.exit(main())
