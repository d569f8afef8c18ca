"""The seed paper's experiments in simulation on the rig with the hardware's imperfections
(models/KneeRig/KneeRigHw*.mo: 17-bit encoder, noisy pressure sensors, valve hysteresis, knee
Coulomb friction, a one-sample delay), every run through pneumo.sweep with the deployed
runtime's fixed-step integrator (sdirk2, 1 ms).

1. Tuning: each controller by multi-start Nelder-Mead over the logarithms of its gains
   (examples/paper/tuning.py), the same budget of cost evaluations for all four, on the
   training set (0, 1 and 2 kg at 0.25 Hz; cost: the mean over it of mean error + 0.1
   MaxError after the first second).
2. Evaluation of the frozen gains on the seed's whole test set: Table 3 (0.25 Hz, no load),
   the 0.4 and 0.8 Hz sines, Table 4 (1-4 kg) and the gait, for every controller, with the
   errors over the cycles after the first (the start-up cycle and the last cycle apart); the
   Table 3 run again with IDA as a cross-check of the fixed-step integrator.
3. Robustness: each tuned controller on sampled rigs (muscle radii, valve conductances, knee
   friction, load position varied uniformly), the same rigs for all four.
4. Capacity: the torque the muscles can produce along the reference against the torque the
   reference demands, per load and frequency.
5. Frequency: the frequency runs without gravity, and sines of several amplitudes and
   frequencies (a linear loop's error grows with the frequency; the large swing's need not).
6. Hoses between the valves and the muscles (IDA; the fixed-step integrator at 1 ms fails).

Writes OUTDIR/results.csv, tuning.csv, convergence.csv, ida_check.csv, diagnostics.csv,
frequency_check.csv, frequency_amplitude.csv, hoses.csv, capacity.csv, runs.txt
lines on standard output, timing.txt, trace CSVs and the PNG figures (matplotlib);
examples/paper/reproduce adds the angle figures and report.md.

usage: PYTHONPATH=build/python python3 examples/paper/experiments.py OUTDIR [--quick]
       [--models DIR] [--scheduler ADDRESS | --local N] [--budget N] [--samples N]
With --scheduler the simulations run on that Dask cluster, with --local N on N local worker
processes, else on threads of this process.
"""

import argparse
import concurrent.futures
import math
import os
import random
import sys
import threading
import time

import numpy as np

import pneumo

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import tuning  # noqa: E402

CONTROLLERS = [
    ("EPSMC", "KneeRigHwEPSMC.mo", ["ctrl.Kp", "ctrl.H", "ctrl.I", "ctrl.Gamma"]),
    ("PSMC", "KneeRigHwPSMC.mo", ["ctrl.K", "ctrl.B", "ctrl.L", "ctrl.H"]),
    ("PID", "KneeRigHwPID.mo", ["ctrl.kp", "ctrl.ki", "ctrl.kd"]),
    ("FUZZY", "KneeRigHwFUZZY.mo", ["ctrl.ke", "ctrl.kde", "ctrl.ku"]),
]
SETTLE = 1.0  # seconds left out of the tuning cost, and of the errors of runs shorter than two cycles
TRAINING = [(0.0, 0.25), (1.0, 0.25), (2.0, 0.25)]  # (load kg, frequency Hz)
FIXED_STEP = dict(solver="sdirk2", step=1e-3, interval=1e-3)
# The rig parameters the robustness study varies, each uniformly within +-spread of nominal.
UNCERTAIN = [
    ("rig.flexor.data.r0", 0.10),   # muscle radius: force ~ r0^2, +-21 %
    ("rig.extensor.data.r0", 0.10),
    ("rig.flexor.data.k_TL", 0.10),  # Tondu-Lopez k: force at a contraction
    ("rig.extensor.data.k_TL", 0.10),
    ("rig.valveF.C", 0.20),         # valve gain (sonic conductance of a path)
    ("rig.valveE.C", 0.20),
    ("rig.shank.d", 0.20),          # viscous knee friction
    ("knee_coulomb", 0.20),         # Coulomb knee friction
    ("rig.shank.l_load", 0.10),     # load position along the shank
]
# The frequency-amplitude experiment: sine amplitudes about 40 deg and frequencies (no load).
AMPLITUDES = (5.0, 10.0, 20.0, 30.0)
SWEEP_FREQUENCIES = (0.1, 0.25, 0.4, 0.6, 0.8, 1.0)
# The hose experiment: hoses of these lengths (4 mm bore) between each valve and its muscle,
# N_HOSE segments each; IDA, since the fixed-step integrator at 1 ms does not converge on them.
HOSE_LENGTHS = (0.5, 1.0, 2.0)
N_HOSE = 4
IDA = dict(interval=1e-3, rtol=1e-6)
# Load and frequency of each robustness run of a sampled rig.
ROBUST_RUNS = [(0.0, 0.25), (2.0, 0.25), (4.0, 0.25), (0.0, 0.4), (0.0, 0.8)]


def trace(r, settle=0.0):
    """time, desired, actual from settle on, one row per instant (right limits at events
    dropped)."""
    t = r.time
    keep = np.ones(len(t), dtype=bool)
    keep[1:] = t[1:] != t[:-1]
    keep &= t >= settle
    return t[keep], r["theta_d_deg"][keep], r["theta_deg"][keep]


def period(r):
    """The reference's cycle: 1 / ref_freq (the gait runs set ref_freq = 1 / gait period)."""
    return 1.0 / float(r["ref_freq"][0])


def steady_start(r):
    """Errors are taken over the whole cycles after the first. The first cycle is the start-up:
    the loop, its integrators and the muscles' pressures settle from their start values, and
    its error is mostly the largest of the run. A fixed settling time would leave it in the
    slow runs only (the first cycle ends at 4 s at 0.25 Hz, at 1.25 s at 0.8 Hz) and make the
    error fall with the frequency. Runs shorter than two cycles (--quick) leave out SETTLE."""
    T = period(r)
    return T if 2 * T <= r.time[-1] + 1e-9 else SETTLE


def max_error(r):
    _, desired, actual = trace(r, steady_start(r))
    return float(np.max(np.abs(desired - actual)))


def mean_error(r):
    _, desired, actual = trace(r, steady_start(r))
    return float(np.mean(np.abs(desired - actual)))


def startup_max_error(r):
    """The largest error in the first cycle (the start-up, left out of max_error)."""
    t, desired, actual = trace(r)
    first = t <= period(r)
    return float(np.max(np.abs(desired[first] - actual[first])))


def last_cycle_max_error(r):
    """The largest error in the run's last whole cycle: the steady state where the loop has
    settled (EPSMC's integral term settles over several cycles at 0.25 Hz)."""
    t, desired, actual = trace(r)
    T = period(r)
    last = t >= (t[-1] - T if t[-1] >= 2 * T else steady_start(r))
    return float(np.max(np.abs(desired[last] - actual[last])))


def settled_error(r):
    """The tuning cost of one run: mean error + 0.1 MaxError over the samples after the first
    second (seed eq. 34), so that the tuning weighs the start-up as well as the steady state."""
    _, desired, actual = trace(r, SETTLE)
    e = np.abs(desired - actual)
    return float(np.mean(e) + 0.1 * np.max(e))


METRICS = {"max_error": max_error, "mean_error": mean_error,
           "startup_max_error": startup_max_error, "last_cycle_max_error": last_cycle_max_error,
           "tuning_cost": settled_error}
EVALUATION_VARS = ["theta_deg", "theta_d_deg", "ref_freq", "rig.flexor.p", "rig.extensor.p"]


def where_it_fails(r, supply, freq):
    """Where the largest error occurs (reference angle, phase in the cycle) and how close the
    flexor comes to the supply: its peak gauge pressure (bar) and the fraction of the time
    after the first cycle spent within 0.2 bar of the supply (saturated)."""
    t = r.time
    keep = np.ones(len(t), dtype=bool)
    keep[1:] = t[1:] != t[:-1]
    keep &= t >= steady_start(r)
    err = np.abs(r["theta_d_deg"][keep] - r["theta_deg"][keep])
    k = int(np.argmax(err))
    phase = (t[keep][k] * freq) % 1.0 if freq > 0 else float("nan")
    pf = r["rig.flexor.p"][keep]
    saturated = float(np.mean(pf >= supply - 0.2e5))
    return (f"{r['theta_d_deg'][keep][k]:g},{phase:g},{(pf.max() - 101325) / 1e5:g},"
            f"{saturated:g}")


class Experiments:
    def __init__(self, models, out, quick, client, budget, samples):
        self.models, self.out, self.quick, self.client = models, out, quick, client
        self.budget = budget or (12 if quick else 400)
        self.samples = samples or (3 if quick else 200)
        self.stop = 4.0 if quick else 20.0
        self.tune_stop = 3.0 if quick else 8.0
        self.robust_stop = 3.0 if quick else 8.0
        self.simulations = 0
        self.lock = threading.Lock()

    def sweep(self, model, cases, stop, outdir=None, vars=("theta_deg", "theta_d_deg", "ref_freq"),
              **options):
        with self.lock:
            self.simulations += len(cases)
        options = options or FIXED_STEP
        return pneumo.sweep(model, cases, stop=stop, vars=list(vars), metrics=METRICS,
                            client=self.client, outdir=outdir, progress=False, **options)

    @staticmethod
    def case(gain_names, gains, load=0.0, freq=0.25, gait=False, extra=None):
        c = dict(zip(gain_names, gains))
        c.update({"load_mass": load, "ref_freq": 0.5 if gait else freq,
                  "ref_gait": 1.0 if gait else 0.0})
        c.update(extra or {})
        return c

    def tune(self, model, name, gain_names):
        """Multi-start Nelder-Mead over the log gains on the training set; each batch of
        points is one sweep of points x training cases."""
        stop = self.tune_stop

        def costs(points):
            cases = [self.case(gain_names, [math.exp(x) for x in p], load, freq)
                     for p in points for load, freq in TRAINING]
            df = self.sweep(model, cases, stop)
            per = [row.tuning_cost if row.status == "ok" else 1e3 for row in df.itertuples()]
            n = len(TRAINING)
            return [float(np.mean(per[k * n:(k + 1) * n])) for k in range(len(points))]

        x0 = [math.log(model.parameter(g)) for g in gain_names]
        best, cost, history = tuning.tune(costs, x0, self.budget, count=4, step=0.5,
                                          spread=1.0, seed=1)
        return [math.exp(x) for x in best], cost, history

    def controller(self, name, file, gain_names):
        model = pneumo.load(os.path.join(self.models, file))
        gains, cost, history = self.tune(model, name, gain_names)
        runs = [("table3", 0.0, 0.25, False), ("frequency", 0.0, 0.4, False),
                ("frequency", 0.0, 0.8, False), ("gait", 0.0, 0.0, True)]
        runs += [("table4", kg, 0.25, False) for kg in (1.0, 2.0, 3.0, 4.0)]
        cases = [self.case(gain_names, gains, load, freq, gait) for _, load, freq, gait in runs]
        folder = os.path.join(self.out, "sweeps", name)
        df = self.sweep(model, cases, self.stop, outdir=folder, vars=EVALUATION_VARS)
        supply = model.parameter("rig.p_supply")
        bad = df[df["status"] != "ok"]
        if len(bad):
            raise RuntimeError(f"{name}: {bad['error'].iloc[0]}")
        rows, lines, diagnostics = [], [], []
        for k, (experiment, load, freq, gait) in enumerate(runs):
            mx, mean = df["max_error"][k], df["mean_error"][k]
            rows.append(f"{experiment},{name},{load:g},{0.0 if gait else freq:g},{mx:g},{mean:g},\n")
            label = "gait" if gait else f"{freq:g}Hz"
            what = "gait" if gait else f"{freq:g} Hz"
            lines.append(f"{experiment:<9} {name:<6} load {load:.0f} kg {what:<7} MaxError "
                         f"{mx:6.2f} deg  mean {mean:6.2f} deg")
            r = pneumo.read_csv(os.path.join(folder, "cases", f"{k:06d}.csv"))
            diagnostics.append(f"{experiment},{name},{load:g},{0.0 if gait else freq:g},"
                               + where_it_fails(r, supply, 0.0 if gait else freq)
                               + f",{df['startup_max_error'][k]:g},"
                               + f"{df['last_cycle_max_error'][k]:g}\n")
            t, desired, actual = trace(r)
            with open(os.path.join(self.out, f"trace_{experiment}_{name}_{load:g}kg_{label}.csv"),
                      "w") as f:
                f.write("time,desired_deg,actual_deg,error_deg\n")
                for i in range(0, len(t), 10):
                    f.write(f"{t[i]:g},{desired[i]:g},{actual[i]:g},{desired[i] - actual[i]:g}\n")
        # The fixed-step integrator against IDA on the Table 3 run.
        ida = self.sweep(model, [cases[0]], self.stop, interval=1e-3, rtol=1e-6)
        check = (f"{name},{df['max_error'][0]:g},{df['mean_error'][0]:g},"
                 f"{ida['max_error'][0]:g},{ida['mean_error'][0]:g}\n")
        robust = self.robustness(model, name, gain_names, gains)
        tuning_rows = "".join(f"{name},{g},{v:g},{len(history)},{cost:g}\n"
                              for g, v in zip(gain_names, gains))
        convergence = "".join(f"{name},{k + 1},{c:g}\n" for k, c in enumerate(history))
        return dict(rows="".join(rows) + robust, tuning=tuning_rows, lines=lines,
                    diagnostics="".join(diagnostics),
                    convergence=convergence, check=check, history=history,
                    converged=tuning.converged(history))

    def frequency_check(self):
        """The frequency runs again without gravity (rig.shank.g = 0), the tuned gains of
        OUT/tuning.csv. At the top of the sine the knee needs the gravity torque less the
        reference's deceleration J A w^2, which falls as the frequency rises; without gravity it
        is J A w^2 alone, which grows. If the error then grows with the frequency, its fall on
        the full rig comes from that torque balance at the top, not from the loop."""
        import pandas as pd
        tuned = pd.read_csv(os.path.join(self.out, "tuning.csv"))
        lines = ["controller,freq_hz,gravity_scale,max_error_deg,mean_error_deg\n"]
        for name, file, gain_names in CONTROLLERS:
            model = pneumo.load(os.path.join(self.models, file))
            gains = [float(tuned[(tuned.controller == name) & (tuned.gain == g)].value.iloc[0])
                     for g in gain_names]
            g = model.parameter("rig.shank.g")
            runs = [(f, k) for k in (1.0, 0.0) for f in (0.25, 0.4, 0.8)]
            cases = [self.case(gain_names, gains, 0.0, f, extra={"rig.shank.g": k * g})
                     for f, k in runs]
            df = self.sweep(model, cases, self.stop)
            for i, (f, k) in enumerate(runs):
                lines.append(f"{name},{f:g},{k:g},{df['max_error'][i]:g},{df['mean_error'][i]:g}\n")
        with open(os.path.join(self.out, "frequency_check.csv"), "w") as f:
            f.write("".join(lines))

    def frequency_amplitude(self):
        """Each tuned controller (gains of OUT/tuning.csv) on sines of every amplitude and
        frequency of AMPLITUDES x SWEEP_FREQUENCIES about 40 deg, no load: a tracking loop's
        error grows with the frequency where it is linear (small amplitudes); where it does
        not, the large swing (the muscles' force at their largest contraction) sets it."""
        import pandas as pd
        tuned = pd.read_csv(os.path.join(self.out, "tuning.csv"))
        amps = (5.0, 30.0) if self.quick else AMPLITUDES
        freqs = (0.25, 0.8) if self.quick else SWEEP_FREQUENCIES
        lines = ["controller,amp_deg,freq_hz,max_error_deg,mean_error_deg,startup_max_error_deg,"
                 "last_cycle_max_error_deg\n"]
        for name, file, gain_names in CONTROLLERS:
            model = pneumo.load(os.path.join(self.models, file))
            gains = [float(tuned[(tuned.controller == name) & (tuned.gain == g)].value.iloc[0])
                     for g in gain_names]
            runs = [(a, f) for a in amps for f in freqs]
            cases = [self.case(gain_names, gains, 0.0, f,
                               extra={"ref_offset_deg": 40.0, "ref_amp_deg": a}) for a, f in runs]
            df = self.sweep(model, cases, self.stop)
            for i, (a, f) in enumerate(runs):
                lines.append(f"{name},{a:g},{f:g},{df['max_error'][i]:g},{df['mean_error'][i]:g},"
                             f"{df['startup_max_error'][i]:g},{df['last_cycle_max_error'][i]:g}\n")
        with open(os.path.join(self.out, "frequency_amplitude.csv"), "w") as f:
            f.write("".join(lines))

    def hoses(self):
        """Each tuned controller with a hose between each valve and its muscle (the library's
        Pneumo.Lines.Hose, KneeRigParts.JointDrive's useHoses), Table 3's run and 2 kg, with
        IDA; and whether the deployed runtime's fixed-step integrator (sdirk2, 1 ms) completes
        the same run."""
        import pandas as pd
        tuned = pd.read_csv(os.path.join(self.out, "tuning.csv"))
        lengths = (1.0,) if self.quick else HOSE_LENGTHS
        lines = ["controller,hose_m,load_kg,max_error_deg,mean_error_deg,sdirk2_1ms\n"]
        for name, file, gain_names in CONTROLLERS:
            base = file[:-3]
            text = (f"model {base}Hoses\n  extends {base}(rig(useHoses = true, L_hose = L_hose, "
                    f"N_hose = {N_HOSE}));\n  parameter Real L_hose(unit = \"m\") = 1;\n"
                    f"end {base}Hoses;\n")
            model = pneumo.load_string(text, f"{base}Hoses.mo", libraries=[self.models])
            gains = [float(tuned[(tuned.controller == name) & (tuned.gain == g)].value.iloc[0])
                     for g in gain_names]
            runs = [(L, load) for L in lengths for load in (0.0, 2.0)]
            cases = [self.case(gain_names, gains, load, 0.25, extra={"L_hose": L})
                     for L, load in runs]
            df = self.sweep(model, cases, self.stop, **IDA)
            fixed = self.sweep(model, cases, self.stop)
            for i, (L, load) in enumerate(runs):
                ok = "yes" if fixed["status"][i] == "ok" else "no"
                lines.append(f"{name},{L:g},{load:g},{df['max_error'][i]:g},{df['mean_error'][i]:g},"
                             f"{ok}\n")
        with open(os.path.join(self.out, "hoses.csv"), "w") as f:
            f.write("".join(lines))

    def rigs(self, model):
        """The sampled rigs: the same for every controller (one seeded generator)."""
        rng = random.Random(2026)
        nominal = {n: model.parameter(n) for n, _ in UNCERTAIN}
        out = []
        for s in range(self.samples):
            rig = {n: nominal[n] * (1 + rng.uniform(-w, w)) for n, w in UNCERTAIN}
            rig["noise_seed"] = 1 + 7919 * (s + 1)
            out.append(rig)
        return out

    def robustness(self, model, name, gain_names, gains):
        # The controller keeps the nominal rig's model (EPSMC's gravity and friction terms).
        known = {}
        for n in ("mgl_model", "J_model", "d_model", "coulomb_model"):
            if n in model.parameters:
                known[n] = model.parameter(n)
        rigs = self.rigs(model)
        cases, index = [], []
        for s, rig in enumerate(rigs):
            for load, freq in ROBUST_RUNS:
                # The controller's model of the load's torque stays at the nominal position.
                extra = dict(rig, **known)
                if "mgl_model" in known:
                    extra["mgl_model"] = self.nominal_mgl(model, load)
                    extra["J_model"] = self.nominal_J(model, load)
                cases.append(self.case(gain_names, gains, load, freq, extra=extra))
                index.append((s, load, freq))
        df = self.sweep(model, cases, self.robust_stop)
        rows = []
        for k, (s, load, freq) in enumerate(index):
            row = df.iloc[k]
            if row["status"] != "ok":
                mx = mean = float("nan")
            else:
                mx, mean = row["max_error"], row["mean_error"]
            rows.append(f"robustness,{name},{load:g},{freq:g},{mx:g},{mean:g},{s}\n")
        return "".join(rows)

    @staticmethod
    def nominal_mgl(model, load):
        g = model.parameter("rig.shank.g")
        return (model.parameter("rig.shank.m") * model.parameter("rig.shank.l_com")
                + load * model.parameter("rig.shank.l_load")) * g

    @staticmethod
    def nominal_J(model, load):
        return (model.parameter("rig.shank.J_segment") + model.parameter("rig.shank.J_add")
                + load * model.parameter("rig.shank.l_load") ** 2)

    def run(self):
        os.makedirs(self.out, exist_ok=True)
        began = time.perf_counter()
        # The four controllers at once: their sweeps share the cores or the cluster.
        with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
            done = list(pool.map(lambda c: self.controller(*c), CONTROLLERS))
        with open(os.path.join(self.out, "results.csv"), "w") as f:
            f.write("experiment,controller,load_kg,freq_hz,max_error_deg,mean_error_deg,sample\n")
            f.write("".join(d["rows"] for d in done))
        with open(os.path.join(self.out, "tuning.csv"), "w") as f:
            f.write("controller,gain,value,evaluations,cost_deg\n")
            f.write("".join(d["tuning"] for d in done))
        with open(os.path.join(self.out, "convergence.csv"), "w") as f:
            f.write("controller,evaluation,best_cost_deg\n")
            f.write("".join(d["convergence"] for d in done))
        with open(os.path.join(self.out, "diagnostics.csv"), "w") as f:
            f.write("experiment,controller,load_kg,freq_hz,theta_d_at_max_error_deg,"
                    "phase_at_max_error,flexor_p_max_bar,flexor_saturated_fraction,"
                    "startup_max_error_deg,last_cycle_max_error_deg\n")
            f.write("".join(d["diagnostics"] for d in done))
        with open(os.path.join(self.out, "ida_check.csv"), "w") as f:
            f.write("controller,max_error_sdirk2,mean_error_sdirk2,max_error_ida,mean_error_ida\n")
            f.write("".join(d["check"] for d in done))
        for (name, _, _), d in zip(CONTROLLERS, done):
            print("\n".join(d["lines"]))
            print(f"tuning    {name:<6} converged: {'yes' if d['converged'] else 'no'}")
        with open(os.path.join(self.out, "converged.csv"), "w") as f:
            f.write("controller,evaluations,best_cost_deg,best_cost_at_two_thirds_deg,converged\n")
            for (name, _, _), d in zip(CONTROLLERS, done):
                h = d["history"]
                f.write(f"{name},{len(h)},{h[-1]:g},{h[len(h) - len(h) // 3 - 1]:g},"
                        f"{'yes' if d['converged'] else 'no'}\n")
        self.frequency_check()
        self.frequency_amplitude()
        self.hoses()
        rig_model = pneumo.load(os.path.join(self.models, CONTROLLERS[0][1]))
        capacity(rig_model, self.out)
        summaries(self.out)
        rig_table(rig_model, self.out)
        figures(self.out)
        seconds = time.perf_counter() - began
        where = "a Dask cluster" if self.client else f"{os.cpu_count()} threads"
        print(f"all runs: {seconds:.1f} s ({self.simulations} closed-loop simulations on {where})")
        with open(os.path.join(self.out, "timing.txt"), "w") as f:
            f.write(f"total_s={seconds:g} simulations={self.simulations} run_length_s={self.stop:g}"
                    f" tuning_run_length_s={self.tune_stop:g}"
                    f" robustness_run_length_s={self.robust_stop:g}"
                    f" budget={self.budget} samples={self.samples}\n")


def capacity(model, out):
    """Static torque capacity of the muscle pair along the 10-70 deg sine against the torque
    the reference demands (inverse dynamics of the shank), per load and frequency.

    Capacity: the flexor at the supply pressure with the extensor vented (flexion), and the
    reverse (extension), from the Tondu-Lopez law F = pi r0^2 p (a (1 - k eps)^2 - b), F >= 0,
    at each muscle's contraction eps(theta) on the pulley."""
    p = model.parameter
    r, pa = p("rig.r"), p("rig.flexor.p_ambient")
    ps = p("rig.p_supply") - pa
    L0 = p("rig.flexor.L0")
    r0, alpha0, k = p("rig.flexor.data.r0"), p("rig.flexor.data.alpha0"), p("rig.flexor.data.k_TL")
    a, b = 3 / math.tan(alpha0) ** 2, 1 / math.sin(alpha0) ** 2
    epsF0, epsE0 = p("rig.eps_flexor0"), p("rig.eps_extensor0")

    def force(pg, eps):
        return np.maximum(math.pi * r0 ** 2 * pg * (a * (1 - k * eps) ** 2 - b), 0.0)

    m, lcom, L, g = p("rig.shank.m"), p("rig.shank.l_com"), p("rig.shank.l_load"), p("rig.shank.g")
    Jseg, d = p("rig.shank.J_segment") + p("rig.shank.J_add"), p("rig.shank.d")
    tc, wc = p("knee_coulomb"), p("rig.shank.w_coulomb")
    off, amp = p("ref_offset_deg"), p("ref_amp_deg")
    rows = ["load_kg,freq_hz,phase,theta_deg,demand_nm,flexion_max_nm,extension_max_nm\n"]
    for load in (0.0, 1.0, 2.0, 3.0, 4.0):
        for freq in (0.25, 0.4, 0.8):
            w = 2 * math.pi * freq
            phase = np.linspace(0, 1, 201)
            t = phase / freq
            th = np.radians(off - amp * np.cos(w * t))
            dth = np.radians(amp * w * np.sin(w * t))
            ddth = np.radians(amp * w ** 2 * np.cos(w * t))
            J = Jseg + load * L ** 2
            demand = J * ddth + (m * lcom + load * L) * g * np.sin(th) + d * dth + tc * np.tanh(dth / wc)
            flex = r * force(ps, epsF0 + r * th / L0)
            ext = r * force(ps, epsE0 - r * th / L0)
            for i in range(len(phase)):
                rows.append(f"{load:g},{freq:g},{phase[i]:g},{math.degrees(th[i]):g},"
                            f"{demand[i]:g},{flex[i]:g},{-ext[i]:g}\n")
    with open(os.path.join(out, "capacity.csv"), "w") as f:
        f.write("".join(rows))


def summaries(out):
    """robustness_summary.csv (quantiles per controller and run) and capacity_summary.csv
    (peak demand against the capacity at that angle, per load and frequency)."""
    import pandas as pd
    res = pd.read_csv(os.path.join(out, "results.csv"))
    rob = res[res.experiment == "robustness"]
    lines = ["controller,load_kg,freq_hz,rigs,failed,median_max_deg,p90_max_deg,worst_max_deg,"
             "median_mean_deg,p90_mean_deg\n"]
    for name in [c[0] for c in CONTROLLERS]:
        for load, freq in ROBUST_RUNS:
            v = rob[(rob.controller == name) & (rob.load_kg == load) & (rob.freq_hz == freq)]
            ok = v.dropna(subset=["max_error_deg"])
            if len(v) == 0:
                continue
            q = lambda col, x: float(np.quantile(ok[col], x)) if len(ok) else float("nan")
            lines.append(f"{name},{load:g},{freq:g},{len(v)},{len(v) - len(ok)},"
                         f"{q('max_error_deg', 0.5):.3f},{q('max_error_deg', 0.9):.3f},"
                         f"{q('max_error_deg', 1.0):.3f},{q('mean_error_deg', 0.5):.3f},"
                         f"{q('mean_error_deg', 0.9):.3f}\n")
    with open(os.path.join(out, "robustness_summary.csv"), "w") as f:
        f.write("".join(lines))
    cap = pd.read_csv(os.path.join(out, "capacity.csv"))
    lines = ["load_kg,freq_hz,peak_demand_nm,theta_at_peak_deg,flexion_capacity_there_nm,"
             "demand_over_capacity_at_70deg\n"]
    for (load, freq), c in cap.groupby(["load_kg", "freq_hz"]):
        k = c.demand_nm.idxmax()
        top = c.loc[c.theta_deg.idxmax()]
        lines.append(f"{load:g},{freq:g},{c.demand_nm[k]:.2f},{c.theta_deg[k]:.1f},"
                     f"{c.flexion_max_nm[k]:.2f},{top.demand_nm / top.flexion_max_nm:.2f}\n")
    with open(os.path.join(out, "capacity_summary.csv"), "w") as f:
        f.write("".join(lines))


def rig_table(model, out):
    """The rig's geometry and pressures (from the model) beside what the seed states."""
    p = model.parameter
    rows = [
        ("pulley radius (moment arm)", f"{p('rig.r') * 1e3:g} mm", "30 mm"),
        ("muscles", f"DMSP-20, L0 = {p('rig.flexor.L0') * 1e3:g} mm", "DMSP-20-200N-RM (length not stated)"),
        ("supply pressure", f"{(p('rig.p_supply') - 101325) / 1e5:.1f} bar gauge",
         "compressor 8 bar, regulator 0.5-8.5 bar (setting not stated)"),
        ("flexor pre-stretch at 0 deg", f"{-p('rig.eps_flexor0') * 100:g} %", "not stated"),
        ("extensor contraction at 0 deg", f"{p('rig.eps_extensor0') * 100:g} %", "not stated"),
        ("shank and foot", f"{p('rig.shank.m'):.2f} kg, {p('rig.shank.L') * 1e3:.0f} mm (Winter, 1.8 m, 75 kg)",
         "not stated"),
        ("load position", f"{p('rig.shank.l_load') * 1e3:.0f} mm from the knee", "\"the end of shank part\""),
        ("reference", f"{p('ref_offset_deg') - p('ref_amp_deg'):g}-{p('ref_offset_deg') + p('ref_amp_deg'):g} deg",
         "+-60 deg sine (beyond the muscles' stroke on a 30 mm pulley)"),
        ("mean pressure of the allocation", f"{(p('alloc.p_mean') - 101325) / 1e5:.1f} bar gauge", "not stated"),
        ("sampling", f"{1 / p('Ts'):g} Hz", "xPC target (rate not stated)"),
    ]
    with open(os.path.join(out, "rig.csv"), "w") as f:
        f.write("quantity|simulated rig|seed\n")
        f.write("".join(f"{a}|{b}|{c}\n" for a, b, c in rows))


def figures(out):
    """Convergence, error summary, robustness box plots and capacity, from the CSVs."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    colours = {"EPSMC": "tab:blue", "PSMC": "tab:orange", "PID": "tab:green",
               "FUZZY": "tab:red"}
    names = [c[0] for c in CONTROLLERS]
    conv = pd.read_csv(os.path.join(out, "convergence.csv"))
    for name in names:
        c = conv[conv.controller == name]
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(c.evaluation, c.best_cost_deg, color=colours[name])
        n = len(c)
        ax.axvspan(n - n // 3, n, color="0.9", label="last third")
        ax.set_xlabel("cost evaluations (each: 3 training runs)")
        ax.set_ylabel("best cost (deg)")
        ax.set_yscale("log")
        ax.set_title(f"{name}: best cost against evaluations")
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"fig_tuning_{name}.png"), dpi=90)
        plt.close(fig)

    res = pd.read_csv(os.path.join(out, "results.csv"))
    nominal = res[res.experiment != "robustness"]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    t3 = nominal[(nominal.freq_hz == 0.25)]
    for name in names:
        rows = t3[(t3.controller == name) & (t3.experiment.isin(["table3", "table4"]))]
        rows = rows.sort_values("load_kg")
        axes[0][0].plot(rows.load_kg, rows.max_error_deg, "o-", color=colours[name], label=name)
        axes[1][0].plot(rows.load_kg, rows.mean_error_deg, "o-", color=colours[name], label=name)
        fr = nominal[(nominal.controller == name) & (nominal.load_kg == 0) &
                     (nominal.experiment.isin(["table3", "frequency"]))].sort_values("freq_hz")
        axes[0][1].plot(fr.freq_hz, fr.max_error_deg, "o-", color=colours[name], label=name)
        axes[1][1].plot(fr.freq_hz, fr.mean_error_deg, "o-", color=colours[name], label=name)
    for ax, y, x in ((axes[0][0], "MaxError (deg)", "load (kg), 0.25 Hz"),
                     (axes[1][0], "mean error (deg)", "load (kg), 0.25 Hz"),
                     (axes[0][1], "MaxError (deg)", "frequency (Hz), no load"),
                     (axes[1][1], "mean error (deg)", "frequency (Hz), no load")):
        ax.set_ylabel(y)
        ax.set_xlabel(x)
        ax.grid(True, alpha=0.3)
    axes[0][0].legend()
    fig.suptitle("Tuned controllers on the nominal rig with imperfections")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_errors.png"), dpi=90)
    plt.close(fig)

    rob = res[res.experiment == "robustness"]
    if len(rob):
        runs = sorted({(l, f) for l, f in zip(rob.load_kg, rob.freq_hz)}, key=lambda x: (x[1], x[0]))
        for metric, label in (("max_error_deg", "MaxError (deg)"), ("mean_error_deg", "mean error (deg)")):
            fig, ax = plt.subplots(figsize=(11, 4.5))
            positions, data, cols, ticks = [], [], [], []
            for j, (load, freq) in enumerate(runs):
                for i, name in enumerate(names):
                    v = rob[(rob.controller == name) & (rob.load_kg == load) &
                            (rob.freq_hz == freq)][metric].dropna()
                    positions.append(j * (len(names) + 1) + i)
                    data.append(v.to_numpy())
                    cols.append(colours[name])
                ticks.append((j * (len(names) + 1) + 1.5, f"{load:g} kg, {freq:g} Hz"))
            bp = ax.boxplot(data, positions=positions, widths=0.8, patch_artist=True,
                            showfliers=True, flierprops=dict(markersize=2))
            for patch, col in zip(bp["boxes"], cols):
                patch.set_facecolor(col)
            ax.set_xticks([p for p, _ in ticks])
            ax.set_xticklabels([s for _, s in ticks])
            ax.set_ylabel(label)
            ax.set_yscale("log")
            ax.legend([plt.Rectangle((0, 0), 1, 1, color=colours[n]) for n in names], names)
            n = int(rob["sample"].max()) + 1 if len(rob) else 0
            ax.set_title(f"Robustness: {n} sampled rigs per controller")
            fig.tight_layout()
            fig.savefig(os.path.join(out, f"fig_robustness_{metric.split('_')[0]}.png"), dpi=90)
            plt.close(fig)

    amp_file = os.path.join(out, "frequency_amplitude.csv")
    if os.path.exists(amp_file):
        fa = pd.read_csv(amp_file)
        fig, axes = plt.subplots(1, len(names), figsize=(14, 4), sharey=True)
        for ax, name in zip(axes, names):
            for amp, c in fa[fa.controller == name].groupby("amp_deg"):
                ax.plot(c.freq_hz, c.max_error_deg, "o-", label=f"+-{amp:g} deg")
            ax.set_title(name)
            ax.set_xlabel("frequency (Hz)")
            ax.set_yscale("log")
            ax.grid(True, alpha=0.3)
        axes[0].set_ylabel("MaxError after the first cycle (deg)")
        axes[0].legend(fontsize=8)
        fig.suptitle("Sines about 40 deg: MaxError against frequency for each amplitude, no load")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "fig_frequency_amplitude.png"), dpi=90)
        plt.close(fig)

    cap = pd.read_csv(os.path.join(out, "capacity.csv"))
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.5), sharey=True)
    loads = sorted(cap.load_kg.unique())
    for ax, freq in zip(axes, (0.25, 0.4, 0.8)):
        base = cap[(cap.freq_hz == freq) & (cap.load_kg == 0)]
        ax.plot(base.phase, base.flexion_max_nm, "k--", label="flexion capacity (6 bar)")
        ax.plot(base.phase, base.extension_max_nm, "k:", label="extension capacity (6 bar)")
        for load in loads:
            c = cap[(cap.freq_hz == freq) & (cap.load_kg == load)]
            ax.plot(c.phase, c.demand_nm, label=f"demand, {load:g} kg")
        ax.set_xlabel("phase of the cycle (0: 10 deg, 0.5: 70 deg)")
        ax.set_title(f"{freq:g} Hz")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("knee torque (N.m, flexion positive)")
    axes[0].legend(fontsize=7)
    fig.suptitle("Torque the 10-70 deg sine demands against what the muscles can produce")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_capacity.png"), dpi=90)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(prog="experiments.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("out")
    parser.add_argument("--quick", action="store_true",
                        help="short runs, a small tuning budget, few sampled rigs (for tests)")
    parser.add_argument("--budget", type=int, help="cost evaluations per controller (default 400)")
    parser.add_argument("--samples", type=int, help="sampled rigs per controller (default 200)")
    parser.add_argument("--models", default=os.path.join(HERE, "..", "..", "models", "KneeRig"))
    parser.add_argument("--frequency-check-only", action="store_true",
                        help="only the frequency runs without gravity, the frequency-amplitude "
                             "runs and the hose runs, with the gains of OUT/tuning.csv")
    parser.add_argument("--report-only", action="store_true",
                        help="no simulations: the summaries and figures again from OUT's CSVs")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler to run on")
    where.add_argument("--local", metavar="N", type=int, help="N local Dask worker processes")
    args = parser.parse_args()
    try:
        if args.frequency_check_only:
            study = Experiments(args.models, args.out, args.quick, None, args.budget, args.samples)
            study.frequency_check()
            study.frequency_amplitude()
            study.hoses()
        elif args.report_only:
            rig_model = pneumo.load(os.path.join(args.models, CONTROLLERS[0][1]))
            capacity(rig_model, args.out)
            summaries(args.out)
            rig_table(rig_model, args.out)
            figures(args.out)
        elif args.scheduler or args.local:
            from distributed import Client, LocalCluster
            if args.scheduler:
                cluster, client = None, Client(args.scheduler, timeout=30)
            else:
                cluster = LocalCluster(n_workers=args.local, threads_per_worker=1,
                                       host="127.0.0.1", dashboard_address=None)
                client = Client(cluster)
            try:
                Experiments(args.models, args.out, args.quick, client, args.budget,
                            args.samples).run()
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
        else:
            Experiments(args.models, args.out, args.quick, None, args.budget, args.samples).run()
    except pneumo.ModelError as e:
        print(e, file=sys.stderr)
        return 1
    except (OSError, RuntimeError, ValueError) as e:
        print(f"experiments.py: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
