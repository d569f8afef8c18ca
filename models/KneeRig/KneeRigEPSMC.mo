/* The knee rig under the extended proxy-based sliding mode controller (the seed's
   EPSMC, eqs. 26-28), sampled at 1 kHz. Its model-based term tau_model is the
   gravity and joint-friction torque the rig model predicts at the measured angle
   and velocity; J is the shank's inertia about the knee. The velocity is taken
   from the joint (on the rig: the differentiated 17-bit encoder). Stop time 20 s.
   Gains: the study's tuned EPSMC gains (examples/paper/reproduce, tuning.csv;
   docs/paper.md), tuned on the rig with the hardware's imperfections
   (KneeRigHwEPSMC.mo) over 0-2 kg at 0.25 Hz, 300 evaluations, converged. */
model KneeRigEPSMC "Knee rig, EPSMC at 1 kHz, tracking an offset sine (or the gait curve)"
  extends KneeRigLoop(redeclare model Controller = Pneumo.Control.SampledEPSMC(J = rig.shank.J, Kp = 412.4, H = 47.03, I = 152.8,
    Gamma = 54.24, phi = 0.05, u_max = 40, Ts = 1e-3, p_start = (ref_offset_deg - ref_amp_deg)*deg));
equation
  // The model-based term: the rig model's gravity and friction torque
  ctrl.tau_model = rig.shank.tau_gravity - rig.shank.tau_friction;
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
end KneeRigEPSMC;
