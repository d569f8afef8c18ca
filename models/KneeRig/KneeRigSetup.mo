/* What every closed loop of the knee rig shares, before the controller's
   signals are wired: the rig, the antagonistic allocation of a joint torque
   command to the two valves, and the reference:
   an offset sine theta_d = offset - amp cos(2 pi f t) (10-70 deg by default,
   inside the rig's 0-90 deg; it starts at the initial angle), or, with
   ref_gait = 1, the knee-flexion gait curve of knee_gait.csv repeated every
   gait_period seconds. Angles in the outputs theta_deg and theta_d_deg. */
partial model KneeRigSetup "Knee rig with its reference, allocation and outputs, the allocation not yet wired to the rig"
  parameter Real ref_freq(unit = "Hz") = 0.25 "Frequency of the sine reference (seed: 0.25, 0.4, 0.8 Hz)";
  parameter Real ref_offset_deg = 40 "Mean angle of the sine reference (deg)";
  parameter Real ref_amp_deg = 30 "Amplitude of the sine reference (deg)";
  parameter Real ref_gait = 0 "1: follow the gait curve instead of the sine";
  parameter Pneumo.Types.Time gait_period = 2 "Duration of one gait cycle on the rig";
  parameter Pneumo.Types.Mass load_mass = 0 "Load at the end of the shank";
  parameter String gaitFile = "knee_gait.csv" "Gait curve (see examples/paper/gait/README.md)";
  final parameter Real deg = Pneumo.Constants.pi/180 "One degree in radians";
  KneeRig rig(load_mass = load_mass, theta_start = (ref_offset_deg - ref_amp_deg)*deg);
  Pneumo.Control.AntagonisticAllocation alloc(r = rig.r, kF = 1.8e-3, p_mean = 4e5, kv = 5e-5);
  Real phase(unit = "1") "Position in the gait cycle, 0-1";
  Real theta_d(unit = "rad") "Reference angle";
  Real dtheta_d(unit = "rad/s") "Reference angular velocity";
  Real ddtheta_d(unit = "rad/s2") "Reference angular acceleration";
  Real theta_deg "Measured knee angle (deg)";
  Real theta_d_deg "Reference knee angle (deg)";
protected
  Real w(unit = "rad/s") = 2*Pneumo.Constants.pi*ref_freq "Angular frequency of the sine";
equation
  // Reference: offset sine, or the gait curve
  phase = time/gait_period - floor(time/gait_period);
  theta_d = if ref_gait > 0.5 then Pneumo.Functions.interpolateCsv(gaitFile, 2, phase)*deg else (ref_offset_deg - ref_amp_deg*cos(w*time))*deg;
  dtheta_d = if ref_gait > 0.5 then Pneumo.Functions.interpolateCsv(gaitFile, 3, phase)*deg/gait_period else ref_amp_deg*w*sin(w*time)*deg;
  ddtheta_d = if ref_gait > 0.5 then Pneumo.Functions.interpolateCsv(gaitFile, 4, phase)*deg/gait_period^2 else ref_amp_deg*w^2*cos(w*time)*deg;
  theta_deg = rig.theta_meas/deg;
  theta_d_deg = theta_d/deg;
end KneeRigSetup;
