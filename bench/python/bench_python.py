"""Speed of the Python module and of pneumo.sweep, as ratios against baselines measured in the
same run (docs/python.md, "Speed"):

1. per-case overhead of a sweep beyond the simulation: N short tank cases through
   pneumo.sweep on a one-worker local Dask cluster (and on one thread without Dask), minus the
   same N simulations called directly in a loop, divided by N (with sweep's default batching
   of cases into Dask tasks, and with one case per task);
2. throughput of a sweep of knee-rig cases of about 0.25 s each on two local Dask workers
   against one worker;
3. the EPSMC knee rig's 20 s run through the module against `pneumo simulate` (the run's own
   simulate_ms on both sides, and the wall time of load + run against the CLI process).

usage: PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_python.py [BUILD_DIR]
       [--cases N] [--repeats R] [--skip overhead,throughput,rig]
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
    per_sim = base / n * 1e3
    print(f"overhead: {n} tank cases of {per_sim:.2f} ms each (direct loop {base:.3f} s)")
    print(f"  sweep, one thread, no Dask : {(on_threads - base) / n * 1e3:6.2f} ms per case "
          f"beyond the simulation (total {on_threads:.3f} s)")
    print(f"  sweep, one Dask worker     : {(on_dask - base) / n * 1e3:6.2f} ms per case "
          f"beyond the simulation (total {on_dask:.3f} s; goal < 5 ms; cases batched per task)")
    print(f"  the same, one case per task: {(one_per_task - base) / n * 1e3:6.2f} ms per case "
          f"(total {one_per_task:.3f} s; Dask's own cost per task)")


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
                assert (df["status"] == "ok").all(), df["error"].tolist()
            times[workers] = best
        finally:
            client.close()
            cluster.close()
    print(f"throughput: {n} knee-rig cases of {stop:g} s, {alone:.0f} ms each (simulate_ms "
          f"alone), varying {name}")
    print(f"  one worker  : {times[1]:.2f} s ({n / times[1]:.2f} cases/s; the worker got "
          f"{cores[1]:.2f} cores of CPU)")
    print(f"  two workers : {times[2]:.2f} s ({n / times[2]:.2f} cases/s; the workers got "
          f"{cores[2]:.2f} cores of CPU)")
    print(f"  ratio two / one: {times[1] / times[2]:.2f}x (goal >= 1.8x, on {os.cpu_count()} cores)")


def rig(build, repeats):
    import pneumo
    exe = os.path.join(build, "engine", "cli", "pneumo")
    work = os.path.join(build, "bench-python")
    os.makedirs(work, exist_ok=True)
    out = os.path.join(work, "knee.csv")
    cli_sim, cli_wall, mod_sim, mod_wall = [], [], [], []
    for _ in range(repeats):
        began = time.perf_counter()
        done = subprocess.run([exe, "simulate", KNEE, "--stop", "20", "--vars",
                               "theta_deg,theta_d_deg", "-o", out, "--stats"],
                              capture_output=True, text=True, check=True)
        cli_wall.append(time.perf_counter() - began)
        cli_sim.append(float(re.search(r"simulate_ms=([0-9.]+)", done.stderr).group(1)))
        began = time.perf_counter()
        m = pneumo.load(KNEE)
        r = m.simulate(stop=20, vars=["theta_deg", "theta_d_deg"])
        r.to_csv(os.path.join(work, "knee_module.csv"))
        mod_wall.append(time.perf_counter() - began)
        mod_sim.append(r.stats["simulate_ms"])
    with open(out) as f:
        header = f.readline().strip().split(",")
        rows = [[float(x) for x in line.split(",")] for line in f]
    same = header == ["time"] + r.names and all(
        [row[0] for row in rows] == list(r.time) if k == 0 else
        [row[k] for row in rows] == list(r[header[k]]) for k in range(len(header)))
    print(f"rig: KneeRigEPSMC, 20 s, min of {repeats} (alternating); module's values == CLI's "
          f"CSV: {'yes, bit for bit' if same else 'NO'}")
    print(f"  simulate_ms  CLI {min(cli_sim):8.1f}   module {min(mod_sim):8.1f}   "
          f"module / CLI {min(mod_sim) / min(cli_sim):.3f} (goal <= 1.05)")
    print(f"  wall s       CLI {min(cli_wall):8.3f}   module {min(mod_wall):8.3f}   "
          f"module / CLI {min(mod_wall) / min(cli_wall):.3f} (load + run + CSV)")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("build", nargs="?", default=os.path.join(ROOT, "build"))
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--throughput-cases", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip", default="")
    args = parser.parse_args()
    skip = set(args.skip.split(",")) if args.skip else set()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    if "overhead" not in skip:
        overhead(args.cases, args.repeats)
    if "throughput" not in skip:
        throughput(args.throughput_cases, args.repeats)
    if "rig" not in skip:
        rig(os.path.abspath(args.build), args.repeats)
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    sys.exit(main())
