/* The knee rig with the hardware's imperfections (KneeRigHardwareLoop) under
   EPSMC at 1 kHz, with the study's tuned gains (examples/paper/reproduce).
   Its model-based term is the rig model's nominal gravity and friction torque
   at the measured angle and velocity: mgl_model, d_model and coulomb_model
   follow the rig's parameters unless set (the robustness study keeps them at
   the nominal rig's values while it varies the rig). Stop time 20 s. */
model KneeRigHwEPSMC "Knee rig with sensor noise, quantisation, valve hysteresis, knee friction and delay; EPSMC at 1 kHz"
  extends KneeRigHardwareLoop(redeclare model Controller = Pneumo.Control.SampledEPSMC(J = J_model, Kp = 412.4, H = 47.03, I = 152.8,
    Gamma = 54.24, phi = 0.05, u_max = 40, Ts = Ts, p_start = (ref_offset_deg - ref_amp_deg)*deg));
  parameter Pneumo.Types.Torque mgl_model = rig.shank.mgl "Largest gravity torque as the controller knows it";
  parameter Pneumo.Types.Inertia J_model = rig.shank.J "Inertia as the controller knows it";
  parameter Pneumo.Types.RotationalDampingConstant d_model = rig.shank.d "Viscous friction as the controller knows it";
  parameter Pneumo.Types.Torque coulomb_model = knee_coulomb "Coulomb friction as the controller knows it";
equation
  // The model-based term: the nominal rig's gravity and friction torque at the measured angle and velocity
  ctrl.tau_model = -mgl_model*sin(theta_meas_ctrl) - (d_model*w_meas_ctrl + coulomb_model*tanh(w_meas_ctrl/rig.shank.w_coulomb));
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
end KneeRigHwEPSMC;
