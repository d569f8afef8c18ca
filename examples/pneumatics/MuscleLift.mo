/* ---------------------------------------------------------------------------
 * MuscleLift: a FESTO DMSP-20-200N muscle, fed by an MPYE-5 proportional
 * valve from a 6 bar gauge supply, lifts a 20 kg mass hung from it
 * (pneumo example).
 *
 * What it represents:
 *   supply (7e5 Pa absolute, 293.15 K) -> valve port P; valve port R ->
 *   atmosphere; valve port A -> muscle (3-way use of the 5/3 valve, B
 *   plugged). The muscle hangs from the frame (flange_a, s = 0); its free
 *   end (flange_b) carries the mass, on which gravity pulls in +s (away from
 *   the frame). The valve command is a slow sine about the closed centre,
 *     u = 5 + 4 sin(2 pi 0.5 t) V,
 *   so the valve fills the muscle for 1 s and vents it for 1 s.
 *   Muscle: Tondu-Lopez force model (default), chamber with wall heat
 *   transfer, end stop at 25 % contraction. It starts at its nominal length
 *   L0 = 200 mm with 0.5 bar gauge of residual air, which pulls less than
 *   the 196 N weight, so the mass first sinks a few millimetres.
 *
 * Equations: see docs/components.md (Valves.PartialProportionalValve,
 * Restrictions.PartialOrificeISO6358, Chambers.PartialChamber,
 * Actuators.Muscle):
 *   muscle:  V dp/dt = (kappa-1)(H + Q) - kappa p dV/dt,  V = V(eps)
 *            tension = max(0, pi r0^2 p_gauge [a (1 - k eps)^2 - b])
 *   mass:    m dv/dt = m g - tension + f_stop
 *
 * Run:
 *   pneumo simulate tests/components_pneu/pending/MuscleLift.mo -o out.csv
 *   StopTime = 4 s (two command periods), output every 2 ms.
 *
 * Expected behaviour:
 *   - while u > 5 V the muscle pressure rises towards the supply and the
 *     muscle contracts, lifting the mass (muscle.eps rises to about 0.2);
 *     while u < 5 V it vents and the mass goes down again;
 *   - at the start the muscle is stretched slightly (eps < 0) until the
 *     pressure rises;
 *   - muscle.tension >= 0 throughout, muscle.eps <= 0.25 plus a fraction of a
 *     millimetre of end-stop penetration.
 * ------------------------------------------------------------------------- */
model MuscleLift "A DMSP-20-200N muscle lifting 20 kg, fed by an MPYE-5 proportional valve"
  parameter Real g(unit = "m/s2") = Pneumo.Constants.g_n "Gravity";
  parameter Pneumo.Types.Mass mLoad = 20 "Hanging mass";
  Pneumo.Sources.FixedPressure supply(p = 7e5) "Supply, 6 bar gauge";
  Pneumo.Sources.Atmosphere atmosphere "Exhaust";
  Pneumo.Valves.ProportionalValve53As33 valve "FESTO MPYE-5-M5-010-B used on one work port";
  Pneumo.Actuators.Muscle muscle(p_start = 1.5e5, thermo = Pneumo.Types.Thermo.HeatTransfer) "FESTO DMSP-20-200N";
  Pneumo.Mechanics.Translational.Fixed frame(s0 = 0) "Upper attachment of the muscle";
  Pneumo.Mechanics.Translational.Mass load(m = mLoad, s_start = 0) "Hanging mass";
  Pneumo.Mechanics.Translational.Force gravity "Weight of the mass";
equation
  connect(supply.port, valve.port_P);
  connect(valve.port_R, atmosphere.port);
  connect(valve.port_A, muscle.port);
  connect(frame.flange, muscle.flange_a);
  connect(muscle.flange_b, load.flange_a);
  connect(gravity.flange, load.flange_b);
  gravity.f = mLoad*g;
  valve.u = 5 + 4*sin(2*Pneumo.Constants.pi*0.5*time + 0.3);
  annotation(experiment(StartTime = 0, StopTime = 4, Interval = 0.002, Tolerance = 1e-6));
end MuscleLift;
