/* The knee rig with the hardware's imperfections (KneeRigHardwareLoop) under
   proxy-based sliding mode control at 1 kHz, with the study's tuned gains
   (examples/paper/reproduce). Stop time 20 s. The extends form (not a short
   class) lets the modifier Ts = Ts name the loop's own sample period. */
model KneeRigHwPSMC "Knee rig with sensor noise, quantisation, valve hysteresis, knee friction and delay; PSMC at 1 kHz"
  extends KneeRigHardwareLoop(redeclare model Controller = Pneumo.Control.SampledPSMC(K = 206.4, B = 44.54, L = 7352, H = 0.002115, u_max = 40, Ts = Ts));
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
end KneeRigHwPSMC;
