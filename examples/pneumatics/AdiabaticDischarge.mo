/* ---------------------------------------------------------------------------
 * AdiabaticDischarge: the same 0.1 l tank blown down from 6 bar absolute
 * through the same ISO 6358-1 orifice, four times, with each thermodynamic
 * model of Pneumo.Chambers.Volume (pneumo example).
 *
 * What it represents:
 *   tankIso: isothermal (T = 293.15 K throughout; examples/tank/TankDischarge.mo);
 *   tankAd:  adiabatic: mass and energy balance, the gas expands and cools;
 *   tankPoly: polytropic, n = 1.2, T = T_start (p/p_start)^((n-1)/n);
 *   tankHT:  energy balance with wall heat transfer h A (T_wall - T),
 *            h = 20 W/(m2 K) on A = 6 V^(2/3) = 0.0129 m2 (a 0.1 l cube),
 *            wall at 293.15 K.
 *   Each discharges through C = 4e-9 m3/(s Pa), b = 0.3 into its own
 *   atmosphere at 101325 Pa (one boundary each: the four outlets do not mix).
 *
 * Equations (adiabatic, V rigid):
 *   V dp/dt = kappa R T m_flow          (m_flow < 0: outflow at the tank's h = cp T)
 *   m cv dT/dt = R T m_flow             (the same balance written for T)
 *   so p/p0 = (T/T0)^(kappa/(kappa-1)) along the way (isentropic), and while
 *   choked p = p0 (1 + q a sqrt(T0) t)^(-1/q), q = (kappa-1)/(2 kappa),
 *   a = kappa R C rho0 sqrt(293.15 K)/V.
 *
 * Run:
 *   pneumo simulate examples/pneumatics/AdiabaticDischarge.mo -o out.csv
 *   StopTime = 0.45 s (before the tanks reach the ambient pressure, where the
 *   upwind switches of the energy balance sit exactly at zero flow), output
 *   every 1 ms; run with --stop 1 to see the tails.
 *
 * Expected behaviour:
 *   - tankAd loses pressure faster than tankIso (the gas cools as it
 *     expands: p(0.1) = 3.506e5 against 4.026e5 Pa) but keeps more mass
 *     (0.200 g against 0.120 g at the end); it ends at 101325 Pa and
 *     T = 293.15 (101325/6e5)^(0.4/1.4) = 176.36 K;
 *   - tankPoly lies between the two;
 *   - tankHT follows tankAd at first (T = 252.7 K at 0.1 s), then the wall
 *     heats the gas back towards 293.15 K (T = 256.6 K at 1 s and rising,
 *     time constant m cv/(h A) of a few seconds), and the warming gas keeps
 *     leaving, so its pressure stays slightly above the ambient.
 * ------------------------------------------------------------------------- */
model AdiabaticDischarge "A 0.1 l tank at 6 bar blown down with isothermal, adiabatic, polytropic and heat-transfer gas models"
  Pneumo.Chambers.Volume tankIso(V = 1e-4, p_start = 6e5, thermo = Pneumo.Types.Thermo.Isothermal) "Isothermal tank";
  Pneumo.Chambers.Volume tankAd(V = 1e-4, p_start = 6e5, thermo = Pneumo.Types.Thermo.Adiabatic) "Adiabatic tank";
  Pneumo.Chambers.Volume tankPoly(V = 1e-4, p_start = 6e5, thermo = Pneumo.Types.Thermo.Polytropic, n = 1.2) "Polytropic tank, n = 1.2";
  Pneumo.Chambers.Volume tankHT(V = 1e-4, p_start = 6e5, thermo = Pneumo.Types.Thermo.HeatTransfer) "Tank with wall heat transfer";
  Pneumo.Restrictions.OrificeISO6358 oIso(C = 4e-9, b = 0.3) "Outlet of tankIso";
  Pneumo.Restrictions.OrificeISO6358 oAd(C = 4e-9, b = 0.3) "Outlet of tankAd";
  Pneumo.Restrictions.OrificeISO6358 oPoly(C = 4e-9, b = 0.3) "Outlet of tankPoly";
  Pneumo.Restrictions.OrificeISO6358 oHT(C = 4e-9, b = 0.3) "Outlet of tankHT";
  Pneumo.Sources.Atmosphere atmIso "Ambient air at 101325 Pa and 293.15 K";
  Pneumo.Sources.Atmosphere atmAd "Ambient air at 101325 Pa and 293.15 K";
  Pneumo.Sources.Atmosphere atmPoly "Ambient air at 101325 Pa and 293.15 K";
  Pneumo.Sources.Atmosphere atmHT "Ambient air at 101325 Pa and 293.15 K";
equation
  connect(tankIso.ports[1], oIso.port_a);
  connect(tankAd.ports[1], oAd.port_a);
  connect(tankPoly.ports[1], oPoly.port_a);
  connect(tankHT.ports[1], oHT.port_a);
  connect(oIso.port_b, atmIso.port);
  connect(oAd.port_b, atmAd.port);
  connect(oPoly.port_b, atmPoly.port);
  connect(oHT.port_b, atmHT.port);
  annotation(experiment(StartTime = 0, StopTime = 0.45, Interval = 0.001, Tolerance = 1e-6));
end AdiabaticDischarge;
