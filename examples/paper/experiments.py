"""The seed paper's experiments in simulation, every run through pneumo.sweep: Table 3 (four
controllers, 0.25 Hz sine, no load), Table 4 (EPSMC with 1-4 kg), the 0.4 and 0.8 Hz runs and
gait tracking. Each controller is tuned once on the no-load 0.25 Hz case by Nelder-Mead over
the logarithms of its gains with the same budget, then frozen. Writes OUTDIR/results.csv,
OUTDIR/tuning.csv, OUTDIR/runs.txt, OUTDIR/timing.txt and one trace CSV per run for the plots
(examples/paper/reproduce adds the figures and report.md).

usage: PYTHONPATH=build/python python3 examples/paper/experiments.py OUTDIR [--quick]
       [--models DIR] [--scheduler ADDRESS | --local N]
With --scheduler the simulations run on that Dask cluster, with --local N on N local worker
processes, else on threads of this process.
"""

import argparse
import concurrent.futures
import math
import os
import sys
import threading
import time

import numpy as np

import pneumo

HERE = os.path.dirname(os.path.abspath(__file__))
CONTROLLERS = [
    ("EPSMC", "KneeRigEPSMC.mo", ["ctrl.Kp", "ctrl.H", "ctrl.I", "ctrl.Gamma"]),
    ("PSMC", "KneeRigPSMC.mo", ["ctrl.K", "ctrl.B", "ctrl.L", "ctrl.H"]),
    ("PID", "KneeRigPID.mo", ["ctrl.kp", "ctrl.ki", "ctrl.kd"]),
    ("FUZZY", "KneeRigFUZZY.mo", ["ctrl.ke", "ctrl.kde", "ctrl.ku"]),
]
SETTLE = 1.0  # seconds left out of the errors (seed eq. 34: the samples after the first second)


def trace(r, settle=0.0):
    """time, desired, actual from settle on, one row per instant (right limits at events
    dropped)."""
    t = r.time
    keep = np.ones(len(t), dtype=bool)
    keep[1:] = t[1:] != t[:-1]
    keep &= t >= settle
    return t[keep], r["theta_d_deg"][keep], r["theta_deg"][keep]


def max_error(r):
    _, desired, actual = trace(r, SETTLE)
    return float(np.max(np.abs(desired - actual)))


def mean_error(r):
    _, desired, actual = trace(r, SETTLE)
    return float(np.mean(np.abs(desired - actual)))


METRICS = {"max_error": max_error, "mean_error": mean_error}


class Experiments:
    def __init__(self, models, out, quick, client):
        self.models, self.out, self.quick, self.client = models, out, quick, client
        self.stop = 4.0 if quick else 12.0
        self.simulations = 0
        self.lock = threading.Lock()

    def sweep(self, model, cases, stop, outdir=None):
        with self.lock:
            self.simulations += len(cases)
        return pneumo.sweep(model, cases, stop=stop, vars=["theta_deg", "theta_d_deg"],
                            metrics=METRICS, client=self.client, outdir=outdir, progress=False,
                            interval=1e-3, rtol=1e-5)

    @staticmethod
    def case(gain_names, gains, load=0.0, freq=0.25, gait=False):
        c = dict(zip(gain_names, gains))
        c.update({"load_mass": load, "ref_freq": 0.5 if gait else freq,
                  "ref_gait": 1.0 if gait else 0.0})
        return c

    def tune(self, model, name, gain_names):
        """Nelder-Mead over the log gains; each batch of cost evaluations is one sweep."""
        n = len(gain_names)
        budget = 6 if self.quick else 16
        evaluations = 0
        stop = 3.0 if self.quick else 6.0

        def costs(points):
            nonlocal evaluations
            evaluations += len(points)
            cases = [self.case(gain_names, [math.exp(x) for x in p]) for p in points]
            df = self.sweep(model, cases, stop)
            return [row.mean_error + 0.1 * row.max_error if row.status == "ok" else 1e9
                    for row in df.itertuples()]

        start = [math.log(model.parameter(g)) for g in gain_names]
        simplex = [list(start)]
        for j in range(n):
            p = list(start)
            p[j] += 0.5
            simplex.append(p)
        f = costs(simplex)
        while evaluations < budget:
            order = sorted(range(n + 1), key=lambda j: f[j])
            simplex, f = [simplex[j] for j in order], [f[j] for j in order]
            centroid = [sum(simplex[j][i] for j in range(n)) / n for i in range(n)]

            def along(t):
                return [centroid[i] + t * (simplex[n][i] - centroid[i]) for i in range(n)]

            r = along(-1.0)
            fr, = costs([r])
            if fr < f[0]:
                e = along(-2.0)
                fe, = costs([e])
                simplex[n], f[n] = (e, fe) if fe < fr else (r, fr)
            elif fr < f[n - 1]:
                simplex[n], f[n] = r, fr
            else:
                k = along(0.5)
                fk, = costs([k])
                if fk < f[n]:
                    simplex[n], f[n] = k, fk
                else:
                    for j in range(1, n + 1):
                        simplex[j] = [simplex[0][i] + 0.5 * (simplex[j][i] - simplex[0][i])
                                      for i in range(n)]
                    f[1:] = costs(simplex[1:])
        best = min(range(n + 1), key=lambda j: f[j])
        gains = [math.exp(x) for x in simplex[best]]
        rows = "".join(f"{name},{g},{v:g},{evaluations},{f[best]:g}\n"
                       for g, v in zip(gain_names, gains))
        return gains, rows

    def controller(self, name, file, gain_names):
        model = pneumo.load(os.path.join(self.models, file))
        gains, tuning = self.tune(model, name, gain_names)
        runs = [("table3", 0.0, 0.25, False), ("frequency", 0.0, 0.4, False),
                ("frequency", 0.0, 0.8, False), ("gait", 0.0, 0.0, True)]
        if name == "EPSMC":
            runs += [("table4", kg, 0.25, False) for kg in (1.0, 2.0, 3.0, 4.0)]
        cases = [self.case(gain_names, gains, load, freq, gait) for _, load, freq, gait in runs]
        folder = os.path.join(self.out, "sweeps", name)
        df = self.sweep(model, cases, self.stop, outdir=folder)
        bad = df[df["status"] != "ok"]
        if len(bad):
            raise RuntimeError(f"{name}: {bad['error'].iloc[0]}")
        rows, lines = [], []
        for k, (experiment, load, freq, gait) in enumerate(runs):
            mx, mean = df["max_error"][k], df["mean_error"][k]
            rows.append(f"{experiment},{name},{load:g},{0.0 if gait else freq:g},{mx:g},{mean:g}\n")
            label = "gait" if gait else f"{freq:g}Hz"
            what = "gait" if gait else f"{freq:g} Hz"
            lines.append(f"{experiment:<9} {name:<6} load {load:.0f} kg {what:<7} MaxError "
                         f"{mx:6.2f} deg  mean {mean:6.2f} deg")
            r = pneumo.read_csv(os.path.join(folder, "cases", f"{k:06d}.csv"))
            t, desired, actual = trace(r)
            with open(os.path.join(self.out, f"trace_{experiment}_{name}_{load:g}kg_{label}.csv"),
                      "w") as f:
                f.write("time,desired_deg,actual_deg,error_deg\n")
                for i in range(0, len(t), 10):
                    f.write(f"{t[i]:g},{desired[i]:g},{actual[i]:g},{desired[i] - actual[i]:g}\n")
        return "".join(rows), tuning, lines

    def run(self):
        os.makedirs(self.out, exist_ok=True)
        began = time.perf_counter()
        # Two controllers at a time, as before: their sweeps share the cores or the cluster.
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            done = list(pool.map(lambda c: self.controller(*c), CONTROLLERS))
        with open(os.path.join(self.out, "results.csv"), "w") as f:
            f.write("experiment,controller,load_kg,freq_hz,max_error_deg,mean_error_deg\n")
            f.write("".join(rows for rows, _, _ in done))
        with open(os.path.join(self.out, "tuning.csv"), "w") as f:
            f.write("controller,gain,value,evaluations,cost_deg\n")
            f.write("".join(tuning for _, tuning, _ in done))
        for _, _, lines in done:
            print("\n".join(lines))
        seconds = time.perf_counter() - began
        where = "a Dask cluster" if self.client else f"{os.cpu_count()} threads"
        print(f"all runs: {seconds:.1f} s ({self.simulations} closed-loop simulations on {where})")
        with open(os.path.join(self.out, "timing.txt"), "w") as f:
            f.write(f"total_s={seconds:g} simulations={self.simulations} run_length_s={self.stop:g}\n")


def main():
    parser = argparse.ArgumentParser(prog="experiments.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("out")
    parser.add_argument("--quick", action="store_true",
                        help="short runs and a small tuning budget (for tests)")
    parser.add_argument("--models", default=os.path.join(HERE, "..", "..", "models", "KneeRig"))
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler to run on")
    where.add_argument("--local", metavar="N", type=int, help="N local Dask worker processes")
    args = parser.parse_args()
    try:
        if args.scheduler or args.local:
            from distributed import Client, LocalCluster
            if args.scheduler:
                cluster, client = None, Client(args.scheduler, timeout=30)
            else:
                cluster = LocalCluster(n_workers=args.local, threads_per_worker=1,
                                       host="127.0.0.1", dashboard_address=None)
                client = Client(cluster)
            try:
                Experiments(args.models, args.out, args.quick, client).run()
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
        else:
            Experiments(args.models, args.out, args.quick, None).run()
    except pneumo.ModelError as e:
        print(e, file=sys.stderr)
        return 1
    except (OSError, RuntimeError) as e:
        print(f"experiments.py: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
