/* The knee rig with the hardware's imperfections (KneeRigHardwareLoop) under
   a fuzzy PD at 1 kHz, with the study's tuned gains
   (examples/paper/reproduce). Stop time 20 s. The extends form (not a short
   class) lets the modifier Ts = Ts name the loop's own sample period. */
model KneeRigHwFUZZY "Knee rig with sensor noise, quantisation, valve hysteresis, knee friction and delay; FUZZY at 1 kHz"
  extends KneeRigHardwareLoop(redeclare model Controller = Pneumo.Control.SampledFuzzyPD(ke = 5.272, kde = 0.4101, ku = 114.9, u_max = 40, Ts = Ts));
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
end KneeRigHwFUZZY;
