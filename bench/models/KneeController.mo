/* The part of models/KneeRig/KneeRigEPSMC.mo that runs on the rig's computer, as a model of
   its own for bench/cases/codegen-step: the offset-sine reference, the EPSMC controller sampled
   at 1 kHz (with its model-based torque computed from the measured angle and velocity, as
   the rig's controller must), and the antagonistic allocation to the two valves. The device
   channels: angle, angular velocity and the two pressures in; the two valve voltages out. */
model KneeController "Knee-rig controller side: reference, EPSMC at 1 kHz, allocation"
  parameter Real ref_freq(unit = "Hz") = 0.25 "Frequency of the sine reference";
  parameter Real ref_offset_deg = 40 "Mean angle of the sine reference (deg)";
  parameter Real ref_amp_deg = 30 "Amplitude of the sine reference (deg)";
  final parameter Real deg = Pneumo.Constants.pi/180 "One degree in radians";
  // The shank as the controller knows it (Pneumo.Mechanics.Shank's defaults)
  parameter Real m_shank(unit = "kg") = 0.061*75 "Mass of shank and foot";
  parameter Real L_shank(unit = "m") = 0.246*1.8 "Segment length";
  parameter Real J_shank(unit = "kg.m2") = m_shank*(0.735*L_shank)^2 "Inertia about the knee";
  parameter Real mgl(unit = "N.m") = m_shank*0.606*L_shank*Pneumo.Constants.g_n "Largest gravity torque";
  parameter Real d_joint(unit = "N.m.s/rad") = 0.1 "Viscous joint friction";
  input Real theta(start = 10*Pneumo.Constants.pi/180, unit = "rad") "Measured knee angle";
  input Real w(start = 0, unit = "rad/s") "Measured knee angular velocity";
  input Real p_flexor(start = 2.5e5, unit = "Pa") "Measured flexor pressure";
  input Real p_extensor(start = 2.5e5, unit = "Pa") "Measured extensor pressure";
  output Real u_flexor(unit = "V") "Flexor valve voltage";
  output Real u_extensor(unit = "V") "Extensor valve voltage";
  Pneumo.Control.SampledEPSMC ctrl(J = J_shank, Kp = 575.5, H = 66.18, I = 24.54, Gamma = 87.24, phi = 0.05, u_max = 40, Ts = 1e-3, p_start = (ref_offset_deg - ref_amp_deg)*deg);
  Pneumo.Control.AntagonisticAllocation alloc(r = 0.03, kF = 1.8e-3, p_mean = 4e5, kv = 5e-5);
protected
  Real wr(unit = "rad/s") = 2*Pneumo.Constants.pi*ref_freq "Angular frequency of the sine";
equation
  ctrl.r = (ref_offset_deg - ref_amp_deg*cos(wr*time))*deg;
  ctrl.dr = ref_amp_deg*wr*sin(wr*time)*deg;
  ctrl.ddr = ref_amp_deg*wr^2*cos(wr*time)*deg;
  ctrl.y = theta;
  ctrl.dy = w;
  ctrl.tau_model = -mgl*sin(theta) - d_joint*w;
  alloc.tau = ctrl.u;
  alloc.p_flexor = p_flexor;
  alloc.p_extensor = p_extensor;
  u_flexor = alloc.u_flexor;
  u_extensor = alloc.u_extensor;
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.001));
end KneeController;
