#!/usr/bin/env python3
"""models/KneeRig/KneeRigOpenLoop.mo written by hand for SciPy's solve_ivp.

The same 12-state equations as bench/handwritten/knee_openloop_handwritten.cpp, ported line
by line: two MPYE-5 spools (second order towards their command), four ISO 6358 valve paths,
two isothermal DMSP-20 muscles with the Chou-Hannaford volume and the Tondu-Lopez force, two
end fittings on elastic, damped cables that only pull, and the shank on its pulley. The flexor
valve is at 7 V from 0.5 s to 1.5 s, otherwise both at 5 V: the run is three solve_ivp calls
(0-0.5, 0.5-1.5, 1.5-stop), each restarting from the state where the last one ended, as the
C++ restarts IDA at both switches. The rows are pneumo's: every interval, and both sides of
each switch. States per side (0 flexor, 1 extensor): spool x, v, pressure, fitting s, u; then
knee angle phi and rate w. The Jacobian is analytic (dense 12 x 12) for all three methods.
The right-hand side is plain float arithmetic: on 12 states it is several times faster than
numpy operations on arrays of two.

Prints one line per tolerance:
  scipy method=M rtol=R solve_ms=T solve_cpu_ms=T nfev=.. njev=.. nlu=.. rows=.. csv=FILE
solve_ms is the median over --repeats of the wall time of the three solve_ivp calls alone;
the CSV of the last run is written afterwards, outside the timing.
"""
import argparse
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

PI = math.pi
# Air, supply and exhaust.
R_GAS, T_GAS, P_SUPPLY, P_EXHAUST = 287.05, 293.15, 7e5, 101325.0
RT = R_GAS * T_GAS
# MPYE-5-M5-010-B path (Pneumo.Valves.PartialProportionalValve defaults).
QN, B, M, LEAK, OVERLAP = 100.0 / 60000.0, 0.3, 0.5, 0.002, 0.02
W_SPOOL, ZETA = 2 * PI * 125, 0.7
# ISO 6358 orifice of one path, upstream at T0 (rho0 = 1.185 kg/m3).
C = QN / (7e5 * (1 - ((6.0 / 7.0 - B) / (1 - B)) ** 2) ** M)
GAIN = C * 1.185
PR_LAM = 0.999
SLOPE_LAM = (1 - ((PR_LAM - B) / (1 - B)) ** 2) ** M / (1 - PR_LAM)
# DMSP-20-200N (Pneumo.Actuators.Data.DMSP20_200N; its alpha0 uses this value of pi).
ALPHA0 = 25.3 * 3.14159265358979 / 180
R0, L0, K_TL = 0.010, 0.2, 1.446
V_DEAD, EPS_MAX, P_AMB, K_STOP, D_STOP = 5e-6, 0.25, 101325.0, 1e6, 1e3
C2, S2 = math.cos(ALPHA0) ** 2, math.sin(ALPHA0) ** 2
A_TL, B_TL = 3 / math.tan(ALPHA0) ** 2, 1 / S2
V0 = PI * R0 * R0 * L0
AREA = PI * R0 * R0
EPS_LOCK = 1 - 1 / math.cos(ALPHA0)
# Cables, fittings, pulley and shank (KneeRig.mo, Pneumo.Mechanics).
K_CABLE, D_CABLE, M_END, R_PULLEY = 2e6, 200.0, 0.05, 0.03
M_SHANK, L_SHANK, D_JOINT, G = 0.061 * 75, 0.246 * 1.8, 0.1, 9.80665
J_SHANK = M_SHANK * (0.735 * L_SHANK) ** 2
MGL = M_SHANK * 0.606 * L_SHANK * G
# Per side: sense of the cable's lever and the fitting position where the cable is taut at 0.
SENSE = (1.0, -1.0)
S_TAUT = (0.03 * L0, -0.15 * L0)
SIDE, PHI, W, N = 5, 10, 11, 12
NAMES = ["rig.shank.phi", "rig.flexor.p", "rig.extensor.p"]
COLUMNS = [PHI, 2, SIDE + 2]
# Nominals of the absolute tolerances (spool 1, pressure 1e5 Pa, fitting 0.1 m and 0.1 m/s).
NOMINALS = np.array([1, 1, 1e5, 0.1, 0.1] * 2 + [1, 1], dtype=float)
SWITCHES = (0.5, 1.5)


def phi_flow(pr):
    """ISO 6358 flow function phi(pr) and d(phi)/d(pr)."""
    if pr <= B:
        return 1.0, 0.0
    if pr <= PR_LAM:
        x = (pr - B) / (1 - B)
        g = 1 - x * x
        ph = g ** M
        return ph, M * ph / g * (-2 * x / (1 - B))
    return SLOPE_LAM * (1 - pr), -SLOPE_LAM


def orifice(pa, pb):
    """Mass flow a->b and its derivatives by pa and pb."""
    if pa >= pb:
        pr = pb / pa
        ph, dph = phi_flow(pr)
        return GAIN * pa * ph, GAIN * (ph - pr * dph), GAIN * dph
    pr = pa / pb
    ph, dph = phi_flow(pr)
    return -GAIN * pb * ph, -GAIN * dph, -GAIN * (ph - pr * dph)


def opening(x):
    """Relative opening leak + (1 - leak) clamp((x - overlap)/(1 - overlap), 0, 1) and d/dx."""
    z = (x - OVERLAP) / (1 - OVERLAP)
    d = (1 - LEAK) / (1 - OVERLAP) if 0 < z < 1 else 0.0
    return LEAK + (1 - LEAK) * min(max(z, 0.0), 1.0), d


def forces(i, y):
    """Muscle force on its fitting and cable tension, with their derivatives:
    (muscle, dp, ds, du, cable, ds, du, dphi, dw)."""
    o = i * SIDE
    p, s, u = y[o + 2], y[o + 3], y[o + 4]
    eps, x_dot = -s / L0, -u
    muscle = m_dp = m_ds = m_du = 0.0
    # Tondu-Lopez force on the gauge pressure, never pushing.
    gauge = max(p - P_AMB, 0.0)
    shape = A_TL * (1 - K_TL * eps) ** 2 - B_TL
    model = AREA * gauge * shape
    if model > 0:
        muscle = model
        m_dp = AREA * shape if p > P_AMB else 0.0
        m_ds = AREA * gauge * A_TL * 2 * (1 - K_TL * eps) * (-K_TL) * (-1 / L0)
    # End stops: beyond the stroke (pushing) and beyond the braid lock (pulling).
    if eps > EPS_MAX:
        stop = K_STOP * L0 * (eps - EPS_MAX) + D_STOP * x_dot
        if stop > 0:
            muscle -= stop
            m_ds += K_STOP
            m_du += D_STOP
    elif eps < EPS_LOCK:
        stop = K_STOP * L0 * (eps - EPS_LOCK) + D_STOP * x_dot
        if stop < 0:
            muscle -= stop
            m_ds += K_STOP
            m_du += D_STOP
    # Elastic, damped cable that only pulls.
    sense = SENSE[i]
    stretch = S_TAUT[i] - s - sense * R_PULLEY * y[PHI]
    rate = -u - sense * R_PULLEY * y[W]
    pull = K_CABLE * stretch + D_CABLE * rate
    if stretch >= 0 and pull > 0:
        return (muscle, m_dp, m_ds, m_du, pull, -K_CABLE, -D_CABLE,
                -K_CABLE * sense * R_PULLEY, -D_CABLE * sense * R_PULLEY)
    return muscle, m_dp, m_ds, m_du, 0.0, 0.0, 0.0, 0.0, 0.0


def make_model(x_cmd):
    """rhs(t, y) and jac(t, y) for the spool commands x_cmd = (flexor, extensor)."""

    def evaluate(y, jac):
        dy = [0.0] * N
        torque = 0.0
        for i in (0, 1):
            o = i * SIDE
            x, v, p, s, u = y[o], y[o + 1], y[o + 2], y[o + 3], y[o + 4]
            # Spool: second order towards its command.
            dy[o] = v
            dy[o + 1] = W_SPOOL * W_SPOOL * (x_cmd[i] - x) - 2 * ZETA * W_SPOOL * v
            # Valve paths: supply to A scaled by a+, A to exhaust by a-.
            a_plus, da_plus = opening(x)
            a_minus, da_minus = opening(-x)
            da_minus = -da_minus
            m_in, _, din_dpb = orifice(P_SUPPLY, p)
            m_out, dout_dpa, _ = orifice(p, P_EXHAUST)
            mdot = a_plus * m_in - a_minus * m_out
            # Chamber: V dp/dt = R T mdot - p dV/dt, with V and dV/dt from the contraction.
            eps, eps_dot = -s / L0, -u / L0
            if eps <= EPS_LOCK:
                g = g1 = g2 = 0.0
            else:
                a = 1 - eps
                g = a * (1 - C2 * a * a) / S2
                g1 = (3 * C2 * a * a - 1) / S2
                g2 = -6 * C2 * a / S2
            vol = V_DEAD + V0 * g
            dvdt = V0 * g1 * eps_dot
            dp = (RT * mdot - p * dvdt) / vol
            dy[o + 2] = dp
            # Fitting: m du/dt = cable tension - muscle force.
            f = forces(i, y)
            dy[o + 3] = u
            dy[o + 4] = (f[4] - f[0]) / M_END
            lever = SENSE[i] * R_PULLEY
            torque += lever * f[4]
            if jac is not None:
                dmdot_dx = da_plus * m_in - da_minus * m_out
                dmdot_dp = a_plus * din_dpb - a_minus * dout_dpa
                jac[o, o + 1] = 1.0
                jac[o + 1, o] = -W_SPOOL * W_SPOOL
                jac[o + 1, o + 1] = -2 * ZETA * W_SPOOL
                # d(dp/dt): eps = -s/L0, eps_dot = -u/L0; dV/ds = -V0 g'/L0.
                dvol = -V0 * g1 / L0
                ddvdt_ds = -V0 * g2 / L0 * eps_dot
                ddvdt_du = -V0 * g1 / L0
                jac[o + 2, o] = RT * dmdot_dx / vol
                jac[o + 2, o + 2] = (RT * dmdot_dp - dvdt) / vol
                jac[o + 2, o + 3] = -p * ddvdt_ds / vol - dp * dvol / vol
                jac[o + 2, o + 4] = -p * ddvdt_du / vol
                jac[o + 3, o + 4] = 1.0
                jac[o + 4, o + 2] = -f[1] / M_END
                jac[o + 4, o + 3] = (f[5] - f[2]) / M_END
                jac[o + 4, o + 4] = (f[6] - f[3]) / M_END
                jac[o + 4, PHI] = f[7] / M_END
                jac[o + 4, W] = f[8] / M_END
                jac[W, o + 3] = lever * f[5] / J_SHANK
                jac[W, o + 4] = lever * f[6] / J_SHANK
                jac[W, PHI] += lever * f[7] / J_SHANK
                jac[W, W] += lever * f[8] / J_SHANK
        # Shank: J dw/dt = torque of the cables - gravity - friction.
        dy[PHI] = y[W]
        dy[W] = (torque - MGL * math.sin(y[PHI]) - D_JOINT * y[W]) / J_SHANK
        if jac is not None:
            jac[PHI, W] = 1.0
            jac[W, PHI] -= MGL * math.cos(y[PHI]) / J_SHANK
            jac[W, W] -= D_JOINT / J_SHANK
        return dy

    def rhs(t, y):
        return evaluate(y, None)

    def jacobian(t, y):
        jac = np.zeros((N, N))
        evaluate(y, jac)
        return jac

    return rhs, jacobian


def commands(u_flexor, u_extensor):
    return tuple(min(max((u - 5) / 5, -1.0), 1.0) for u in (u_flexor, u_extensor))


def initial_state(x_cmd, theta0, p0):
    """Released from rest at theta0, both muscles at p0, each fitting where its cable carries
    the muscle's pull (Newton on the fitting's force balance)."""
    y = [0.0] * N
    y[PHI] = theta0
    for i in (0, 1):
        o = i * SIDE
        y[o] = x_cmd[i]
        y[o + 2] = p0
        y[o + 3] = S_TAUT[i] - SENSE[i] * R_PULLEY * theta0 - 1e-4
        for _ in range(50):
            f = forces(i, y)
            y[o + 3] -= (f[4] - f[0]) / (f[5] - f[2])
    return np.array(y)


def check_jacobian():
    """Largest error of the analytic Jacobian against central differences, each column
    relative to its largest entry (the C++ --check-jacobian test)."""
    worst = 0.0
    x_cmd = commands(5, 5)
    y0 = initial_state(x_cmd, 10 * PI / 180, 2.5e5)
    y1 = y0.copy()
    y1[0], y1[2], y1[SIDE + 2] = 0.4, 4e5, 1.5e5
    rhs, jac = make_model(x_cmd)
    for y in (y0, y1):
        analytic = jac(0.0, y)
        for j in range(N):
            h = 1e-6 * max(abs(y[j]), 1.0)
            yp, ym = y.copy(), y.copy()
            yp[j] += h
            ym[j] -= h
            fd = (np.array(rhs(0.0, yp)) - np.array(rhs(0.0, ym))) / (2 * h)
            scale = max(np.max(np.abs(analytic[:, j])), 1e-300)
            worst = max(worst, np.max(np.abs(fd - analytic[:, j])) / scale)
    print(f"jacobian: max relative error {worst:.3e}")
    return 0 if worst < 1e-5 else 1


def solve(y0, stop, interval, rtol, atol, method):
    """The three segments from y0; returns (t, y, nfev, njev, nlu) with pneumo's rows."""
    outputs = int(round(stop / interval))
    grid = np.minimum(np.arange(outputs + 1) * interval, stop)
    ends = [s for s in SWITCHES if s < stop] + [stop]
    y = y0
    t0, ts, ys, nfev, njev, nlu = 0.0, [], [], 0, 0, 0
    for end in ends:
        x_cmd = commands(7 if 0.5 <= t0 < 1.5 else 5, 5)
        rhs, jac = make_model(x_cmd)
        # Output times of the segment, both ends included.
        inner = grid[(grid > t0 + 1e-12) & (grid < end - 1e-12)]
        t_eval = np.concatenate(([t0], inner, [end]))
        sol = solve_ivp(rhs, (t0, end), y, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                        jac=jac)
        if not sol.success:
            raise RuntimeError(f"{method} failed at rtol={rtol} in [{t0}, {end}]: {sol.message}")
        ts.append(sol.t)
        ys.append(sol.y[COLUMNS].T)
        nfev, njev, nlu = nfev + sol.nfev, njev + sol.njev, nlu + sol.nlu
        y, t0 = sol.y[:, -1], end
    return np.concatenate(ts), np.concatenate(ys), nfev, njev, nlu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop", type=float, default=5.0)
    ap.add_argument("--interval", type=float, default=5e-3)
    ap.add_argument("--rtols", help="comma-separated relative tolerances")
    ap.add_argument("--atol-factor", type=float, default=1e-2,
                    help="atol_i = factor*rtol*nominal_i")
    ap.add_argument("--method", default="BDF", choices=["BDF", "Radau", "LSODA"])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--out-prefix")
    ap.add_argument("--check-jacobian", action="store_true",
                    help="compare the analytic Jacobian to central differences, exit 0/1")
    args = ap.parse_args()
    if args.check_jacobian:
        return check_jacobian()
    if not args.rtols or not args.out_prefix:
        ap.error("--rtols and --out-prefix are required")

    y0 = initial_state(commands(5, 5), 10 * PI / 180, 2.5e5)
    for rtol_text in args.rtols.split(","):
        rtol = float(rtol_text)
        atol = args.atol_factor * rtol * NOMINALS
        times, cpu_times = [], []
        for _ in range(args.repeats):
            start, cpu_start = time.perf_counter(), time.process_time()
            try:
                t, y, nfev, njev, nlu = solve(y0, args.stop, args.interval, rtol, atol,
                                             args.method)
            except RuntimeError as e:
                print(f"scipy: {e}", file=sys.stderr)
                return 1
            times.append((time.perf_counter() - start) * 1e3)
            cpu_times.append((time.process_time() - cpu_start) * 1e3)
        csv = f"{args.out_prefix}_{rtol_text}.csv"
        np.savetxt(csv, np.column_stack((t, y)), delimiter=",", fmt="%.17g", comments="",
                   header="time," + ",".join(NAMES))
        print(f"scipy method={args.method} rtol={rtol_text} solve_ms={np.median(times):.3f} "
              f"solve_cpu_ms={np.median(cpu_times):.3f} "
              f"nfev={nfev} njev={njev} nlu={nlu} rows={len(t)} csv={csv}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
