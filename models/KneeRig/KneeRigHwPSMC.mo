/* The knee rig with the hardware's imperfections (KneeRigHardwareLoop) under
   proxy-based sliding mode control at 1 kHz, with the study's tuned gains
   (examples/paper/reproduce). Stop time 20 s. */
model KneeRigHwPSMC "Knee rig with sensor noise, quantisation, valve hysteresis, knee friction and delay; PSMC at 1 kHz"
  extends KneeRigHardwareLoop;
  Pneumo.Control.SampledPSMC ctrl(K = 217.8, B = 44.44, L = 7314, H = 0.00206, u_max = 40, Ts = Ts);
equation
  ctrl.r = theta_d;
  ctrl.dr = dtheta_d;
  ctrl.ddr = ddtheta_d;
  ctrl.y = theta_meas_ctrl;
  ctrl.dy = w_meas_ctrl;
  tau_cmd = ctrl.u;
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
end KneeRigHwPSMC;
