/* ---------------------------------------------------------------------------
 * HoseWave: a 1 kPa pressure step travelling down a closed 20 m hose of 4 mm
 * bore, without and with wall friction (Pneumo.Lines.Hose, N = 50 segments;
 * pneumo example).
 *
 * What it represents:
 *   Both hoses start at 1 bar absolute and 293.15 K. At t = 0 their port_a
 *   is joined to a reservoir at 1.01 bar; port_b is closed.
 *   lossless: useFriction = false (a lossless transmission line);
 *   lossy:    wall friction from the Reynolds number (laminar here, Re < 800,
 *             so lambda = 64/Re: Poiseuille's linear law).
 *
 * Equations (the component's, docs/components.md "Lines"): per segment mass
 *   and energy balances, per momentum cell between segment centres
 *   l dm_flow/dt = A (p_up - p_down - dp_friction). For small steps they are
 *   the telegraph equation p_tt + r p_t = c^2 p_xx with
 *   c = sqrt(kappa R T) = 343.23 m/s and r = 32 mu/(rho d^2) = 30.5 1/s.
 *
 * Run:
 *   pneumo simulate examples/pneumatics/HoseWave.mo --vars rise_lossless,rise_lossy,lossless.p[25] -o out.csv
 *   StopTime = 0.3 s, output every 0.1 ms, rtol 1e-8 (the ringing behind
 *   the front follows the solver's steps closely). rise_lossless and
 *   rise_lossy are the closed ends' pressures minus 1 bar.
 *
 * Expected behaviour:
 *   - lossless.p[50] (the closed end) stays at 1 bar until the wave arrives
 *     after L/c = 58.3 ms, then jumps to 1.02 bar: the step doubled by its
 *     reflection at the closed end; the jump is spread over a few ms and
 *     rings about 1.02 bar (the numerical dispersion of 50 segments: front
 *     width (L dx^2/8)^(1/3)/c = 2.1 ms). At 3 L/c = 175 ms the reflection
 *     from the reservoir end (inverted) brings it back to 1 bar, and so on
 *     with period 4 L/c = 233 ms;
 *   - lossless.p[25] (mid-hose) rises to 1.01 bar at L/(2c) = 29 ms and to
 *     1.02 bar when the reflection passes at 3 L/(2c) = 87 ms;
 *   - lossy.p[50] jumps at 58 ms only to 2 kPa exp(-r L/(2c)) = 0.82 kPa
 *     above 1 bar and then creeps upward (1.19 kPa at 170 ms), following the
 *     telegraph equation's step response (tests/components_pneu/test_hose.cpp
 *     checks both against their closed forms).
 * ------------------------------------------------------------------------- */
model HoseWave "A 1 kPa pressure step down a closed 20 m hose, lossless and with wall friction"
  Pneumo.Sources.FixedPressure reservoirA(p = 1.01e5) "Reservoir of the lossless hose";
  Pneumo.Sources.FixedPressure reservoirB(p = 1.01e5) "Reservoir of the lossy hose";
  Pneumo.Lines.Hose lossless(N = 50, L = 20, d = 4e-3, useFriction = false, p_start = 1e5) "Hose without wall friction";
  Pneumo.Lines.Hose lossy(N = 50, L = 20, d = 4e-3, p_start = 1e5) "Hose with wall friction";
  Real rise_lossless(unit = "Pa") = lossless.p[50] - lossless.p_start "Pressure rise at the closed end of the lossless hose";
  Real rise_lossy(unit = "Pa") = lossy.p[50] - lossy.p_start "Pressure rise at the closed end of the lossy hose";
equation
  connect(reservoirA.port, lossless.port_a);
  connect(reservoirB.port, lossy.port_a);
  annotation(experiment(StartTime = 0, StopTime = 0.3, Interval = 1e-4, Tolerance = 1e-8));
end HoseWave;
