#!/usr/bin/env python3
"""examples/pneumatics/MuscleLift.mo written by hand for SciPy's solve_ivp.

A FESTO DMSP-20-200N muscle fed by an MPYE-5 proportional valve (3-way use) from 7e5 Pa,
venting to 101325 Pa, lifting 20 kg; valve command u = 5 + 4 sin(pi t + 0.3) V. The equations
are those of `pneumo flatten examples/pneumatics/MuscleLift.mo` (components/Pneumo: Valves,
Restrictions.PartialOrificeISO6358, Chambers.PartialChamber with wall heat transfer,
Actuators.Muscle with the Tondu-Lopez force, Mechanics.Translational.Mass), including the
stream mixing at the valve's work port: the upstream temperatures of the two valve paths
depend on the flows through the regularised mixing weights, and the flows on those
temperatures, so each right-hand side solves that small loop by fixed-point iteration (as
pneumo's torn loop does by Newton). States: spool x, v; muscle p, T; load s, v.
The end stops (contraction beyond eps_max = 0.25 or below the braid lock) are written as
plain branches; the run stays between them, so neither side has an event.

Prints one line per tolerance:
  scipy method=M rtol=R solve_ms=T nfev=.. njev=.. rows=.. csv=FILE
"""
import argparse
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

# Media.Air and Constants.
R = 287.05
KAPPA = 1.4
CP = KAPPA * R / (KAPPA - 1)
CV = R / (KAPPA - 1)
T0 = 293.15
RHO0 = 1.185
PI = math.pi
G_N = 9.80665

# Sources.
P_SUPPLY, P_ATM = 7e5, 101325.0
H_SUPPLY = CP * T0
H_ATM = CP * T0

# Valves.PartialProportionalValve defaults.
U_CLOSED, U_SPAN = 5.0, 5.0
QN = 100 / 60000
B, M = 0.3, 0.5
C = QN / (7e5 * (1 - ((6 / 7 - B) / (1 - B)) ** 2) ** M)
W_SPOOL = 2 * PI * 125.0
ZETA = 0.7
OVERLAP, LEAKAGE = 0.02, 0.002
PR_LAM = 0.999
PHI_LAM = (1 - ((PR_LAM - B) / (1 - B)) ** 2) ** M

# Actuators.Muscle with Data.DMSP20_200N, thermo = HeatTransfer.
R0, L0 = 0.010, 0.200
ALPHA0 = 25.3 * 3.14159265358979 / 180
K_TL, EPS_MAX, V_DEAD = 1.446, 0.25, 5e-6
A_TL = 3 / math.tan(ALPHA0) ** 2
B_TL = 1 / math.sin(ALPHA0) ** 2
V0 = PI * R0 ** 2 * L0
EPS_LOCK = 1 - 1 / math.cos(ALPHA0)
COS2, SIN2 = math.cos(ALPHA0) ** 2, math.sin(ALPHA0) ** 2
H_WALL = 20.0
A_WALL = 2 * PI * R0 * L0
T_WALL = T0
K_STOP, D_STOP = 1e6, 1e3
P_START = 1.5e5

# Load.
M_LOAD = 20.0
G = G_N

EPS_MIX = 9.999999999999998e-15  # regularisation of the stream mixing weights


def pos(x):
    """Smooth positive part used by pneumo's inStream mixing: (x + sqrt(eps + x^2))/2."""
    return 0.5 * (x + math.sqrt(EPS_MIX + x * x))


def s_weight(dp, p_up):
    band = (1 - PR_LAM) * p_up
    if dp >= band:
        return 1.0
    if dp <= -band:
        return 0.0
    z = dp / band
    return 0.5 + z * (0.75 - 0.25 * z * z)


def orifice(pa, pb, opening, T_up):
    """Mass flow a->b of PartialOrificeISO6358 with the given upstream temperature."""
    p_up, p_dn = max(pa, pb), min(pa, pb)
    pr = p_dn / p_up
    gain = opening * C * RHO0 * math.sqrt(T0 / T_up)
    if pr > PR_LAM:
        return gain * PHI_LAM / (1 - PR_LAM) * (pa - pb)
    if pr <= B:
        phi = 1.0
    else:
        w = (pr - B) / (1 - B)
        phi = (1 - w * w) ** M
    mag = gain * p_up * phi
    return mag if pa >= pb else -mag


def rhs(t, y):
    x, v, p, T, s, vl = y
    u = 5 + 4 * math.sin(0.3 + PI * t)
    x_cmd = min(1.0, max(-1.0, (u - U_CLOSED) / U_SPAN))
    a_plus = LEAKAGE + (1 - LEAKAGE) * min(1.0, max(0.0, (x - OVERLAP) / (1 - OVERLAP)))
    a_minus = LEAKAGE + (1 - LEAKAGE) * min(1.0, max(0.0, (-x - OVERLAP) / (1 - OVERLAP)))
    open_pa, open_ar = max(a_plus, 0.0), max(a_minus, 0.0)
    h_muscle = CP * T
    s_pa = s_weight(P_SUPPLY - p, max(P_SUPPLY, p))
    s_ar = s_weight(p - P_ATM, max(p, P_ATM))
    # Loop: path flows <-> upstream temperatures through the mixing at port A.
    T_pa = T_ar = T0
    for _ in range(50):
        m_pa = orifice(P_SUPPLY, p, open_pa, T_pa)
        m_ar = orifice(p, P_ATM, open_ar, T_ar)
        m_a = m_ar - m_pa  # valve.port_A.m_flow
        w_ar, w_pa, w_mu = pos(-m_ar), pos(m_pa), pos(m_a)
        in_pa_b = (H_ATM * w_ar + h_muscle * w_mu) / (w_ar + w_mu)
        in_ar_a = (H_SUPPLY * w_pa + h_muscle * w_mu) / (w_pa + w_mu)
        T_pa_new = (H_SUPPLY * s_pa + (1 - s_pa) * in_pa_b) / CP
        T_ar_new = (s_ar * in_ar_a + H_ATM * (1 - s_ar)) / CP
        done = abs(T_pa_new - T_pa) <= 1e-13 * T0 and abs(T_ar_new - T_ar) <= 1e-13 * T0
        T_pa, T_ar = T_pa_new, T_ar_new
        if done:
            break
    m_pa = orifice(P_SUPPLY, p, open_pa, T_pa)
    m_ar = orifice(p, P_ATM, open_ar, T_ar)
    m_flow = m_pa - m_ar  # into the muscle
    w_pa, w_ar = pos(m_pa), pos(-m_ar)
    h_in = (H_SUPPLY * w_pa + H_ATM * w_ar) / (w_pa + w_ar)
    # Muscle geometry and chamber.
    eps = -s / L0
    eps_dot = -vl / L0
    x_dot = eps_dot * L0
    if eps > EPS_LOCK:
        V = V_DEAD + V0 * (1 - eps) * (1 - COS2 * (1 - eps) ** 2) / SIN2
        dVdt = eps_dot * (V0 * ((1 - eps) ** 2 * (3 * COS2) - 1) / SIN2)
    else:
        V, dVdt = V_DEAD, 0.0
    mass = p * V / (R * T)
    H = m_flow * h_in if m_flow > 0 else T * (CP * m_flow)
    Q = H_WALL * A_WALL * (T_WALL - T)
    dp = ((KAPPA - 1) * (H + Q) - KAPPA * p * dVdt) / V
    dT = (H + Q - p * dVdt - m_flow * (CV * T)) / (CV * mass)
    # Force and load.
    p_gauge = max(p - P_ATM, 0.0)
    F_model = PI * R0 ** 2 * p_gauge * (A_TL * (1 - eps * K_TL) ** 2 - B_TL)
    tension = max(F_model, 0.0)
    if eps > EPS_MAX:
        f_stop = max(0.0, x_dot * D_STOP + L0 * K_STOP * (eps - EPS_MAX))
    elif eps < EPS_LOCK:
        f_stop = min(0.0, L0 * K_STOP * (eps - EPS_LOCK) + x_dot * D_STOP)
    else:
        f_stop = 0.0
    f = tension - f_stop
    dv_spool = W_SPOOL ** 2 * (x_cmd - x) - v * (W_SPOOL * (2 * ZETA))
    return [v, dv_spool, dp, dT, vl, (M_LOAD * G - f) / M_LOAD]


NAMES = ["valve.x", "valve.v", "muscle.p", "muscle.T", "load.s", "load.v"]
NOMINALS = np.array([1.0, 1.0, 1e5, 300.0, 0.1, 0.1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop", type=float, default=4.0)
    ap.add_argument("--interval", type=float, default=2e-3)
    ap.add_argument("--rtols", required=True)
    ap.add_argument("--atol-factor", type=float, default=1e-2, help="atol_i = factor*rtol*nominal_i")
    ap.add_argument("--method", default="BDF", choices=["BDF", "Radau", "LSODA"])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--out-prefix", required=True)
    args = ap.parse_args()

    u0 = 5 + 4 * math.sin(0.3)
    y0 = [min(1.0, max(-1.0, (u0 - U_CLOSED) / U_SPAN)), 0.0, P_START, T0, 0.0, 0.0]
    rows = int(round(args.stop / args.interval)) + 1
    t_eval = np.arange(rows) * args.interval
    for rtol_text in args.rtols.split(","):
        rtol = float(rtol_text)
        atol = args.atol_factor * rtol * NOMINALS
        times, cpu_times = [], []
        for _ in range(args.repeats):
            start, cpu_start = time.perf_counter(), time.process_time()
            sol = solve_ivp(rhs, (0.0, args.stop), y0, method=args.method, t_eval=t_eval,
                            rtol=rtol, atol=atol)
            times.append((time.perf_counter() - start) * 1e3)
            cpu_times.append((time.process_time() - cpu_start) * 1e3)
            if not sol.success:
                print(f"scipy: {args.method} failed at rtol={rtol}: {sol.message}", file=sys.stderr)
                return 1
        csv = f"{args.out_prefix}_{rtol_text}.csv"
        np.savetxt(csv, np.column_stack((sol.t, sol.y.T)), delimiter=",", fmt="%.17g",
                   comments="", header="time," + ",".join(NAMES))
        print(f"scipy method={args.method} rtol={rtol_text} solve_ms={np.median(times):.3f} "
              f"solve_cpu_ms={np.median(cpu_times):.3f} "
              f"nfev={sol.nfev} njev={sol.njev} nlu={sol.nlu} rows={len(sol.t)} csv={csv}",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
