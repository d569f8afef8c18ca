/* ---------------------------------------------------------------------------
 * TankCharge: a rigid tank filled through an orifice from a constant-pressure
 * supply (pneumo example, golden test).
 *
 * What it represents:
 *   A 0.1 litre (1e-4 m3) rigid, isothermal tank of air at 1 bar absolute
 *   (1e5 Pa) and 293.15 K is charged from an ideal 6 bar absolute (6e5 Pa)
 *   supply at 293.15 K through a restriction with the ISO 6358-1 law (sonic
 *   conductance C = 4e-9 m3/(s.Pa), critical pressure ratio b = 0.3, subsonic
 *   index subsonicIndex = 0.5, laminar below a drop of 0.1 %, pr_lam = 0.999).
 *
 * Equations (p tank pressure, ps = 6e5 Pa, r = p/ps):
 *   dp/dt = (R T / V) * tank.m_flow,   tank.m_flow = orifice.m_flow
 *   orifice.m_flow = C rho0 ps sqrt(T0/T) phi(r)
 *   phi(r) = 1                                  r <= b          (choked)
 *          = sqrt(1 - ((r - b)/(1 - b))^2)      b < r <= pr_lam (subsonic)
 *          = phi(pr_lam) (1 - r)/(1 - pr_lam)   r > pr_lam      (laminar)
 *   R = 287.05 J/(kg.K), T = T0 = 293.15 K, rho0 = 1.185 kg/m3.
 *
 * Run:
 *   pneumo simulate examples/tank/TankCharge.mo --stop 1 --interval 0.001 -o out.csv
 *   StopTime = 1 s, output every 1 ms, relative tolerance 1e-6.
 *
 * Expected behaviour (closed form: docs/tank-analytic.md,
 * tests/golden/tank_reference.h):
 *   - choked: p rises linearly, dp/dt = R T C rho0 ps sqrt(T0/T)/V
 *     = 2.3932e6 Pa/s, until p = b ps = 1.8e5 Pa at t = 0.033428 s;
 *   - subsonic: (p/ps - b)/(1 - b) = sin((t - 0.033428 s)/0.175498 s), so p
 *     reaches pr_lam ps = 599400 Pa at t = 0.29972 s;
 *   - laminar tail: ps - p decays as exp(-213.13 t): p is within 1 Pa of the
 *     supply by t = 0.33 s and within 0.02 Pa by t = 0.35 s, and stays there
 *     until t = 1 s;
 *   - sample values: p(0.1) = 335525.54 Pa, p(0.2) = 521423.73 Pa,
 *     p(0.3) = 599435.00 Pa;
 *   - orifice.m_flow > 0 (supply to tank) throughout, continuous, no events.
 * ------------------------------------------------------------------------- */
model TankCharge "0.1 l tank at 1 bar absolute charged from a 6 bar absolute supply through an ISO 6358 orifice"
  Pneumo.Sources.FixedPressure supply(p = 6e5) "Ideal supply at 6 bar absolute and 293.15 K";
  Pneumo.Restrictions.OrificeISO6358 orifice(C = 4e-9, b = 0.3, subsonicIndex = 0.5, pr_lam = 0.999)
    "Inlet restriction (upstream temperature T defaults to 293.15 K, the supply temperature)";
  Pneumo.Chambers.Volume tank(V = 1e-4, p_start = 1e5)
    "Rigid isothermal tank, 0.1 l, initially at 1 bar absolute and 293.15 K";
equation
  // Supply -> orifice -> tank
  connect(supply.port, orifice.port_a);
  connect(orifice.port_b, tank.ports[1]);
  annotation(experiment(StartTime = 0, StopTime = 1, Interval = 0.001, Tolerance = 1e-6));
end TankCharge;
