/* ---------------------------------------------------------------------------
 * MuscleOnMSL: a Pneumo muscle and cable driving Modelica Standard Library
 * mechanics, to show that Pneumo's flanges are the MSL's.
 *
 * NEEDS THE MSL on the library path (4.0.0 tested):
 *   pneumo simulate examples/mechanics/MuscleOnMSL.mo -L /path/to/msl -o out.csv
 * Without it pneumo stops with "error: unknown class
 * 'Modelica.Mechanics.Translational.Components.Mass' (this model needs the
 * Modelica Standard Library, which is not on the library path: give the
 * folder that holds Modelica/ with -L DIR)". (The stored answer
 * of this file runs it against a small stand-in written for the test, so that
 * CI needs no MSL; tests/components_mech's MuscleOnMSL test runs it with the
 * real MSL when the environment variable MSL_DIR names it.)
 *
 * What it represents:
 *   A FESTO DMSP-20-200N muscle (Pneumo.Actuators.Muscle), fixed at one end
 *   (Pneumo.Mechanics.Translational.Fixed), is filled from a 6 bar (gauge)
 *   supply through a wide line. Its free end is an MSL sliding mass
 *   (Modelica.Mechanics.Translational.Components.Mass, 0.5 kg) that pulls a
 *   Pneumo cable (CablePulley, r = 30 mm, k = 2e6 N/m) wound on an MSL
 *   rotational inertia (Rotational.Components.Inertia, 0.02 kg.m2), held by
 *   an MSL torsion spring (c = 30 N.m/rad) and damper (1 N.m.s/rad) to an
 *   MSL Rotational.Components.Fixed. Released at rest with the muscle at
 *   ambient pressure, the muscle pressurises, contracts and turns the
 *   inertia against the spring until it settles.
 *
 * Closed form of the rest point (p = the supply pressure, gauge pg): the
 * tension T = pi r0^2 pg (a (1 - k_TL eps)^2 - b) (Tondu-Lopez) is carried
 * by the cable (stretch T/k) and balanced by the spring (c phi = r T); the
 * muscle's contraction eps L0 is the cable stretch plus the pulley's travel
 * r phi, so eps L0 = T (1/k + r^2/c): a quadratic in eps.
 * StopTime = 3 s, output every 10 ms, relative tolerance 1e-6.
 * ------------------------------------------------------------------------- */
model MuscleOnMSL "Pneumo muscle and cable on MSL translational and rotational components"
  parameter Pneumo.Types.AbsolutePressure p_supply = 7.01325e5 "Supply pressure (6 bar gauge)";
  Pneumo.Sources.FixedPressure supply(p = p_supply) "Compressed-air supply";
  Pneumo.Restrictions.OrificeISO6358 line(C = 1e-8) "Supply line";
  Pneumo.Actuators.Muscle muscle(p_start = 101325) "FESTO DMSP-20-200N, relaxed at the start";
  Pneumo.Mechanics.Translational.Fixed anchor "The muscle's fixed end";
  Modelica.Mechanics.Translational.Components.Mass fitting(m = 0.5, s(start = 0, fixed = true), v(start = 0, fixed = true)) "MSL mass: the muscle's end fitting";
  Pneumo.Mechanics.CablePulley cable(r = 0.03, sense = 1, s_taut = 0) "Cable onto the pulley";
  Modelica.Mechanics.Rotational.Components.Inertia pulley(J = 0.02, phi(start = 0, fixed = true), w(start = 0, fixed = true)) "MSL inertia: the pulley and its arm";
  Modelica.Mechanics.Rotational.Components.SpringDamper spring(c = 30, d = 1) "MSL torsion spring and damper";
  Modelica.Mechanics.Rotational.Components.Fixed frame "MSL fixed frame";
equation
  connect(supply.port, line.port_a);
  connect(line.port_b, muscle.port);
  connect(anchor.flange, muscle.flange_a);
  connect(muscle.flange_b, fitting.flange_a);
  connect(fitting.flange_b, cable.flange_a);
  connect(cable.flange_b, pulley.flange_a);
  connect(pulley.flange_b, spring.flange_b);
  connect(spring.flange_a, frame.flange);
  annotation(experiment(StartTime = 0, StopTime = 3, Interval = 0.01, Tolerance = 1e-6));
end MuscleOnMSL;
