/* The knee rig under proxy-based sliding mode control (Kikuuwe et al. 2010),
   sampled at 1 kHz. Stop time 20 s. */
model KneeRigPSMC "Knee rig, PSMC at 1 kHz"
  extends KneeRigLoop;
  Pneumo.Control.SampledPSMC ctrl(K = 60, B = 3, L = 100, H = 0.05, u_max = 40, Ts = 1e-3);
equation
  ctrl.r = theta_d;
  ctrl.dr = dtheta_d;
  ctrl.ddr = ddtheta_d;
  ctrl.y = rig.theta_meas;
  ctrl.dy = rig.shank.w;
  alloc.tau = ctrl.u;
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
end KneeRigPSMC;
