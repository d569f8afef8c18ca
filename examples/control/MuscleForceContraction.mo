/* ---------------------------------------------------------------------------
 * MuscleForceContraction: a FESTO DMSP-20-200N muscle (Pneumo.Actuators.Muscle,
 * Tondu-Lopez force law) held at 6 bar gauge and let contract slowly through
 * its stroke, for fitting the force law to a force-contraction curve
 * (pneumo fit example, docs/control.md).
 *
 * What it represents:
 *   A 7.01325 bar absolute supply (6 bar gauge) feeds the muscle through a
 *   wide line (ISO 6358, C = 1e-7 m3/(s.Pa)), so its pressure stays within
 *   a few Pa of the supply while its volume grows. One end is fixed, the
 *   other follows a prescribed position: the contraction eps grows at
 *   eps_rate from 0 to 24 % in 12 s. The output is the muscle's pull f,
 *   as a test bench's load cell reads it.
 *
 * Tondu-Lopez: f = pi r0^2 p_gauge (a (1 - k eps)^2 - b), a = 3/tan(alpha0)^2,
 *   b = 1/sin(alpha0)^2; the parameters to fit are muscle.data.alpha0 (the braid
 *   angle) and muscle.data.k_TL (the correction factor).
 *
 * Run:
 *   examples/control/muscle_datasheet_curve 1 > muscle.csv      # seeded noise
 *   pneumo fit examples/control/MuscleForceContraction.mo --data muscle.csv \
 *       --params muscle.data.alpha0,muscle.data.k_TL -o muscle_fit.json
 * ------------------------------------------------------------------------- */
model PrescribedContraction "A flange that moves so that a muscle of nominal length L0 contracts at a constant rate"
  parameter Real L0(unit = "m") = 0.2 "Nominal length of the muscle";
  parameter Real eps_rate(unit = "1/s") = 0.02 "Contraction rate";
  Pneumo.Interfaces.Flange_a flange "Moves towards the muscle's fixed end";
equation
  flange.s = -eps_rate*L0*time;
end PrescribedContraction;

model MuscleForceContraction "DMSP-20-200N at 6 bar gauge contracting slowly through 24 % of its stroke"
  Pneumo.Sources.FixedPressure supply(p = 7.01325e5) "6 bar gauge";
  Pneumo.Restrictions.OrificeISO6358 line(C = 1e-7) "A wide supply line";
  Pneumo.Actuators.Muscle muscle(p_start = 7.01325e5) "FESTO DMSP-20-200N";
  Pneumo.Mechanics.Translational.Fixed anchor "The muscle's fixed end";
  PrescribedContraction drive(L0 = muscle.L0, eps_rate = 0.02) "The test bench's drive";
  Real f(unit = "N") "Pull of the muscle, as the load cell reads it";
  Real eps(unit = "1") "Contraction";
equation
  connect(supply.port, line.port_a);
  connect(line.port_b, muscle.port);
  connect(anchor.flange, muscle.flange_a);
  connect(muscle.flange_b, drive.flange);
  f = muscle.f;
  eps = muscle.eps;
  annotation(experiment(StartTime = 0, StopTime = 12, Interval = 0.1, Tolerance = 1e-8));
end MuscleForceContraction;
