/* The knee rig under a discrete PID with a filtered derivative and clamping
   anti-windup, sampled at 1 kHz. Stop time 20 s. */
model KneeRigPID = KneeRigLoop(
  redeclare model Controller = Pneumo.Control.SampledPID(kp = 60, ki = 100, kd = 3, Tf = 0.01, u_max = 40, Ts = 1e-3))
  "Knee rig, PID at 1 kHz"
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
