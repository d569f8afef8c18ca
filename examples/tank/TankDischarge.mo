/* ---------------------------------------------------------------------------
 * TankDischarge: a rigid tank blown down through an orifice into the
 * atmosphere (pneumo example, golden test).
 *
 * What it represents:
 *   A 0.1 litre (1e-4 m3) rigid, isothermal tank of air at 6 bar absolute
 *   (6e5 Pa) and 293.15 K empties through a restriction with the ISO 6358-1
 *   law (sonic conductance C = 4e-9 m3/(s.Pa), critical pressure ratio
 *   b = 0.3, subsonicIndex = 0.5, laminar below a drop of 0.1 %,
 *   pr_lam = 0.999) into the atmosphere at 101325 Pa.
 *
 * Equations (p tank pressure, pa = 101325 Pa, u = pa/p):
 *   dp/dt = (R T / V) * tank.m_flow,   tank.m_flow = -orifice.m_flow
 *   orifice.m_flow = C rho0 p sqrt(T0/T) phi(u)
 *   phi(u) = 1                                  u <= b          (choked)
 *          = sqrt(1 - ((u - b)/(1 - b))^2)      b < u <= pr_lam (subsonic)
 *          = phi(pr_lam) (1 - u)/(1 - pr_lam)   u > pr_lam      (laminar)
 *   R = 287.05 J/(kg.K), T = T0 = 293.15 K, rho0 = 1.185 kg/m3.
 *
 * Run:
 *   pneumo simulate examples/tank/TankDischarge.mo --stop 1 --interval 0.001 -o out.csv
 *   StopTime = 1 s, output every 1 ms, relative tolerance 1e-6.
 *
 * Expected behaviour (closed form: docs/tank-analytic.md,
 * tests/golden/tank_reference.h):
 *   - choked: p = 6e5 exp(-t/tau), tau = V/(R T C rho0 sqrt(T0/T)) = 0.25071 s,
 *     until p = pa/b = 337750 Pa at t = 0.14407 s;
 *   - subsonic: p falls ever more slowly, reaching pa/pr_lam = 101426.4 Pa at
 *     t = 0.54841 s;
 *   - laminar tail: p - pa decays as exp(-213.13 t), so p is within 1 Pa
 *     of the atmosphere by t = 0.571 s and within 0.02 Pa by t = 0.59 s; the
 *     tank then holds its atmospheric mass (0.120 g of the initial 0.713 g)
 *     until t = 1 s;
 *   - sample values: p(0.1) = 402648.83 Pa, p(0.2) = 270319.05 Pa,
 *     p(0.3) = 183513.24 Pa, p(0.4) = 130776.46 Pa, p(0.5) = 105185.22 Pa;
 *   - orifice.m_flow > 0 (tank to atmosphere) throughout, continuous, with
 *     no events (the flow law is wrapped in noEvent).
 * ------------------------------------------------------------------------- */
model TankDischarge "0.1 l tank at 6 bar absolute discharging through an ISO 6358 orifice into the atmosphere"
  Pneumo.Chambers.Volume tank(V = 1e-4, p_start = 6e5)
    "Rigid isothermal tank, 0.1 l, initially at 6 bar absolute and 293.15 K";
  Pneumo.Restrictions.OrificeISO6358 orifice(C = 4e-9, b = 0.3, subsonicIndex = 0.5, pr_lam = 0.999)
    "Outlet restriction (upstream temperature T defaults to 293.15 K, the tank temperature)";
  Pneumo.Sources.Atmosphere atmosphere "Ambient air at 101325 Pa";
equation
  // Tank -> orifice -> atmosphere
  connect(tank.ports[1], orifice.port_a);
  connect(orifice.port_b, atmosphere.port);
  annotation(experiment(StartTime = 0, StopTime = 1, Interval = 0.001, Tolerance = 1e-6));
end TankDischarge;
