/* The knee rig under a Mamdani fuzzy PD controller (5 x 5 rules), sampled at
   1 kHz. Stop time 20 s. */
model KneeRigFUZZY = KneeRigLoop(
  redeclare model Controller = Pneumo.Control.SampledFuzzyPD(ke = 5, kde = 0.5, ku = 30, u_max = 40, Ts = 1e-3))
  "Knee rig, fuzzy PD at 1 kHz"
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
