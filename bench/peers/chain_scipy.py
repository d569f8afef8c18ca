#!/usr/bin/env python3
"""Volume chain (and the tank, n = 1) written by hand for SciPy's solve_ivp.

The equations are those pneumo builds from components/Pneumo for isothermal volumes
(Chambers.Volume, thermo = Isothermal) joined by ISO 6358 orifices
(Restrictions.OrificeISO6358). With every volume at T0 all stream enthalpies are cp*T0, so
the orifices' upstream temperature is T0 and the model reduces to the pressures p_i:

    dp_i/dt = R T0 / V * (w_i - w_(i+1)),   w_k = mass flow from node k-1 to node k,
    w = +/- C rho0 p_up phi(p_dn/p_up),     phi = 1 (pr <= b),
        (1 - ((pr - b)/(1 - b))^2)^m (pr <= pr_lam), phi(pr_lam) (1 - pr)/(1 - pr_lam).

Node 0 is the upstream source (p_up), node n+1 the downstream one (p_down), which may be
absent (the charged tank). The Jacobian is analytic and tridiagonal (sparse for BDF and
Radau; LSODA is told the band and differences it).

Prints one line per tolerance:
  scipy method=M rtol=R solve_ms=T nfev=.. njev=.. nlu=.. rows=.. csv=FILE
solve_ms is the median over --repeats of the wall time of solve_ivp alone (perf_counter);
the CSV of the last run is written afterwards, outside the timing.
"""
import argparse
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
import scipy.sparse as sp

R = 287.05
T0 = 293.15
RHO0 = 1.185


def make_model(args):
    n = args.n
    gain = args.C * RHO0  # C rho0 sqrt(T0/T) with T = T0
    k = R * T0 / args.V
    b, m, pr_lam = args.b, args.m, args.pr_lam
    phi_lam = 1.0 if pr_lam <= b else (1.0 - ((pr_lam - b) / (1.0 - b)) ** 2) ** m
    slope_lam = phi_lam / (1.0 - pr_lam)
    has_down = args.p_down is not None

    def ports(p):
        # Pressures at port a and port b of every orifice.
        if has_down:
            return np.concatenate(([args.p_up], p)), np.concatenate((p, [args.p_down]))
        return np.concatenate(([args.p_up], p[:-1])), p

    def flows(p, with_derivatives):
        pa, pb = ports(p)
        forward = pa >= pb
        p_hi = np.where(forward, pa, pb)
        p_lo = np.where(forward, pb, pa)
        pr = p_lo / p_hi
        x = (pr - b) / (1.0 - b)
        g = np.maximum(1.0 - x * x, 1e-300)
        sub = g ** m
        choked = pr <= b
        laminar = pr > pr_lam
        phi = np.where(choked, 1.0, np.where(laminar, slope_lam * (1.0 - pr), sub))
        mag = gain * p_hi * phi
        w = np.where(forward, mag, -mag)
        if not with_derivatives:
            return w, None, None
        dphi = np.where(choked, 0.0,
                        np.where(laminar, -slope_lam, m * sub / g * (-2.0 * x / (1.0 - b))))
        d_hi = gain * (phi - pr * dphi)
        d_lo = gain * dphi
        dpa = np.where(forward, d_hi, -d_lo)
        dpb = np.where(forward, d_lo, -d_hi)
        return w, dpa, dpb

    def rhs(t, p):
        w, _, _ = flows(p, False)
        if has_down:
            return k * (w[:-1] - w[1:])
        return k * (w - np.concatenate((w[1:], [0.0])))

    def jac(t, p):
        _, dpa, dpb = flows(p, True)
        # Orifice i (0-based) feeds volume i and drains volume i-1.
        main = k * dpb[:n].copy()
        main[:n - 1 + (1 if has_down else 0)] -= k * dpa[1:n + (1 if has_down else 0)]
        lower = k * dpa[1:n]           # d(dp_i)/dp_(i-1) from orifice i
        upper = -k * dpb[1:n]          # d(dp_i)/dp_(i+1) from orifice i+1
        if n == 1:
            return sp.csc_matrix(main.reshape(1, 1))
        return sp.diags([lower, main, upper], [-1, 0, 1], format="csc")

    return rhs, jac


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, required=True)
    ap.add_argument("--V", type=float, required=True)
    ap.add_argument("--p0", type=float, required=True)
    ap.add_argument("--p-up", type=float, required=True)
    ap.add_argument("--p-down", type=float, default=None)
    ap.add_argument("--C", type=float, default=4e-9)
    ap.add_argument("--b", type=float, default=0.3)
    ap.add_argument("--m", type=float, default=0.5)
    ap.add_argument("--pr-lam", type=float, default=0.999)
    ap.add_argument("--stop", type=float, required=True)
    ap.add_argument("--interval", type=float, required=True)
    ap.add_argument("--rtols", required=True, help="comma-separated relative tolerances")
    ap.add_argument("--atol-factor", type=float, default=1e-2, help="atol = factor*rtol*nominal")
    ap.add_argument("--nominal", type=float, default=1e5)
    ap.add_argument("--method", default="BDF", choices=["BDF", "Radau", "LSODA"])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--out-prefix", required=True)
    ap.add_argument("--names", default="volume_%d.p", help="column name pattern")
    args = ap.parse_args()

    rhs, jac = make_model(args)
    rows = int(round(args.stop / args.interval)) + 1
    t_eval = np.arange(rows) * args.interval
    y0 = np.full(args.n, args.p0)
    if "%d" in args.names:
        names = [args.names % (i + 1) for i in range(args.n)]
    else:
        names = [args.names]
    for rtol_text in args.rtols.split(","):
        rtol = float(rtol_text)
        atol = args.atol_factor * rtol * args.nominal
        extra = {"jac": jac} if args.method != "LSODA" else (
            {"lband": 1, "uband": 1} if args.n > 1 else {})
        times, cpu_times = [], []
        for _ in range(args.repeats):
            start, cpu_start = time.perf_counter(), time.process_time()
            sol = solve_ivp(rhs, (0.0, args.stop), y0, method=args.method, t_eval=t_eval,
                            rtol=rtol, atol=atol, **extra)
            times.append((time.perf_counter() - start) * 1e3)
            cpu_times.append((time.process_time() - cpu_start) * 1e3)
            if not sol.success:
                print(f"scipy: {args.method} failed at rtol={rtol}: {sol.message}",
                      file=sys.stderr)
                return 1
        csv = f"{args.out_prefix}_{rtol_text}.csv"
        data = np.column_stack((sol.t, sol.y.T))
        np.savetxt(csv, data, delimiter=",", fmt="%.17g", comments="",
                   header="time," + ",".join(names))
        print(f"scipy method={args.method} rtol={rtol_text} solve_ms={np.median(times):.3f} "
              f"solve_cpu_ms={np.median(cpu_times):.3f} "
              f"nfev={sol.nfev} njev={sol.njev} nlu={sol.nlu} rows={len(sol.t)} csv={csv}",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
