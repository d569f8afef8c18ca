/* The knee rig under proxy-based sliding mode control (Kikuuwe et al. 2010),
   sampled at 1 kHz. Stop time 20 s. */
model KneeRigPSMC = KneeRigLoop(
  redeclare model Controller = Pneumo.Control.SampledPSMC(K = 60, B = 3, L = 100, H = 0.05, u_max = 40, Ts = 1e-3))
  "Knee rig, PSMC at 1 kHz"
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
