/* The knee rig with the hardware's imperfections (KneeRigHardwareLoop) under
   a fuzzy PD at 1 kHz, with the study's tuned gains
   (examples/paper/reproduce). Stop time 20 s. */
model KneeRigHwFUZZY "Knee rig with sensor noise, quantisation, valve hysteresis, knee friction and delay; FUZZY at 1 kHz"
  extends KneeRigHardwareLoop;
  Pneumo.Control.SampledFuzzyPD ctrl(ke = 4.879, kde = 0.3824, ku = 123.3, u_max = 40, Ts = Ts);
equation
  ctrl.r = theta_d;
  ctrl.dr = dtheta_d;
  ctrl.ddr = ddtheta_d;
  ctrl.y = theta_meas_ctrl;
  ctrl.dy = w_meas_ctrl;
  tau_cmd = ctrl.u;
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
end KneeRigHwFUZZY;
