/* The closed loop of the knee rig with the hardware's imperfections between
   the rig and its real-time computer (1 kHz), each a parameter with its
   default here and 0 (or 0 = off) for the ideal signal:
   - encoder quantisation: the TS5700N8501's 17 bits per turn (seed Table 2),
     4.79e-5 rad; the velocity the controllers read is the filtered backward
     difference of the quantised angle (5 ms filter, an assumption);
   - pressure-sensor noise: white Gaussian, 1 kPa standard deviation on each
     sensor (an assumption: 0.1 % of a 0-10 bar transducer's span, about
     four steps of the seed's 12-bit NI PCI-6025E), seeded, reproducible;
   - valve dead band: the MPYE model's spool overlap (2 % of the stroke,
     +-0.1 V about 5 V, the library default) plus valve_deadband (0 here);
     hysteresis 0.04 V wide (0.4 % of the 10 V span: the order of the MPYE
     datasheet's hysteresis, an assumption to verify);
   - knee friction: viscous 0.1 N.m.s/rad (the Shank default) and Coulomb
     0.2 N.m, smoothed over 0.01 rad/s (an assumption for a knee joint on
     plain bearings with cables over a pulley);
   - a one-sample computation delay: the valve voltages computed from the
     samples of t_k reach the valves at t_k+1 (xPC target: read, compute,
     write on the next tick).
   The controller (replaceable model Controller, as in KneeRigLoop) reads
   theta_meas_ctrl and w_meas_ctrl and writes tau_cmd; the allocation runs on
   the noisy sampled pressures. */
partial model KneeRigHardwareLoop "Knee rig, reference and allocation with the hardware's imperfections: 17-bit encoder, noisy pressure sensors, valve hysteresis, knee Coulomb friction, one-sample delay; the controller replaceable"
  extends KneeRigSetup(rig(shank(tau_coulomb = knee_coulomb)));
  parameter Pneumo.Types.Time Ts = 1e-3 "Sample period of the real-time computer";
  parameter Real encoder_bits = 17 "Encoder resolution in bits per turn (TS5700N8501)";
  parameter Pneumo.Types.Angle encoder_resolution = 2*Pneumo.Constants.pi/2^encoder_bits "Angle of one count (0: exact angle)";
  parameter Pneumo.Types.Time velocity_filter = 5e-3 "Time constant of the velocity's filter (an assumption)";
  parameter Pneumo.Types.Pressure pressure_noise = 1e3 "Standard deviation of each pressure sensor's noise (an assumption; 0: none)";
  parameter Real noise_seed = 1 "Seed of the flexor sensor's noise; the extensor's is noise_seed + 500000";
  parameter Real valve_deadband = 0 "Dead band beyond the valve's overlap, half width (V)";
  parameter Real valve_hysteresis = 0.04 "Width of each valve's hysteresis loop (V; 0: none)";
  parameter Pneumo.Types.Torque knee_coulomb = 0.2 "Coulomb friction of the knee (0: none)";
  parameter Real delay_on = 1 "1: one-sample computation delay; 0: none";
  Pneumo.SampledIO.Quantizer encoderCount(resolution = encoder_resolution, Ts = Ts, y_start = rig.theta_start) "Encoder count times its resolution";
  Pneumo.SampledIO.Difference velocity(Tf = velocity_filter, Ts = Ts, u_start = rig.theta_start) "Velocity from the encoder";
  Pneumo.SampledIO.GaussianNoise noiseF(sigma = pressure_noise, seed = noise_seed, Ts = Ts, y_start = rig.p_muscle_start) "Flexor pressure sensor's noise";
  Pneumo.SampledIO.GaussianNoise noiseE(sigma = pressure_noise, seed = noise_seed + 500000, Ts = Ts, y_start = rig.p_muscle_start) "Extensor pressure sensor's noise";
  Pneumo.SampledIO.UnitDelay delayF(on = delay_on, Ts = Ts, y_start = 5) "Flexor command's computation delay";
  Pneumo.SampledIO.UnitDelay delayE(on = delay_on, Ts = Ts, y_start = 5) "Extensor command's computation delay";
  Pneumo.SampledIO.DeadBandHysteresis bandF(b = valve_deadband, h = valve_hysteresis, Ts = Ts) "Flexor valve's hysteresis";
  Pneumo.SampledIO.DeadBandHysteresis bandE(b = valve_deadband, h = valve_hysteresis, Ts = Ts) "Extensor valve's hysteresis";
  Real theta_meas_ctrl(unit = "rad") "Angle the controller reads";
  Real w_meas_ctrl(unit = "rad/s") "Velocity the controller reads";
  Real tau_cmd(unit = "N.m") "Torque the controller asks for";
  replaceable model Controller = Pneumo.Control.SampledPID constrainedby Pneumo.Control.PartialController
    "Controller of the knee torque: reference r, dr, ddr and measurement y, dy in, torque command u out";
  Controller ctrl "Controller, on the real-time computer";
equation
  // Measurements as the real-time computer samples them
  encoderCount.u = rig.theta_meas;
  velocity.u = encoderCount.y;
  theta_meas_ctrl = encoderCount.y;
  w_meas_ctrl = velocity.y;
  noiseF.u = rig.p_flexor_meas;
  noiseE.u = rig.p_extensor_meas;
  // Torque command to valve voltages, one sample late, through the valves' hysteresis
  alloc.tau = tau_cmd;
  alloc.p_flexor = noiseF.y;
  alloc.p_extensor = noiseE.y;
  delayF.u = alloc.u_flexor;
  delayE.u = alloc.u_extensor;
  bandF.u = delayF.y;
  bandE.u = delayE.y;
  rig.u_flexor = bandF.y;
  rig.u_extensor = bandE.y;
  // The controller tracks the reference with the sampled angle and velocity
  ctrl.r = theta_d;
  ctrl.dr = dtheta_d;
  ctrl.ddr = ddtheta_d;
  ctrl.y = theta_meas_ctrl;
  ctrl.dy = w_meas_ctrl;
  tau_cmd = ctrl.u;
end KneeRigHardwareLoop;
