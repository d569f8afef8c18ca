/* KneeRigEPSMC (the main job: the knee rig under the extended proxy-based
   sliding mode controller at 1 kHz, offset sine 10-70 deg at 0.25 Hz) with a
   hose of length L_hose (default 1 m; 4 mm bore, N_hose = 10 segments,
   Pneumo.Lines.Hose, gas-wall heat transfer 24 W/(m2 K)) between each valve's
   port A and its muscle. The hoses add the volume of their bore to each
   muscle's and delay the valve's pressure by L_hose/c (2.9 ms per metre) plus
   their flow resistance; the pressure sensors sit at the muscles, the
   controller and gains are KneeRigEPSMC's (tuned without hoses).

   This file mirrors KneeRig, KneeRigSetup, KneeRigLoop and KneeRigEPSMC
   (nested RigWithHoses: KneeRig with the two hoses), since the rig in
   KneeRigSetup is not replaceable; the equations are those files'.

   Run: pneumo simulate models/KneeRig/KneeRigHoses.mo --set L_hose=2 -o out.csv
   Stop time 20 s. */
model KneeRigHoses "Knee rig, EPSMC at 1 kHz, with a hose of length L_hose between each valve and its muscle"
  parameter Pneumo.Types.Length L_hose = 1 "Length of each hose between valve and muscle";
  parameter Integer N_hose = 10 "Segments per hose (structural: set it in a variant, not with --set)";
  parameter Real ref_freq(unit = "Hz") = 0.25 "Frequency of the sine reference (seed: 0.25, 0.4, 0.8 Hz)";
  parameter Real ref_offset_deg = 40 "Mean angle of the sine reference (deg)";
  parameter Real ref_amp_deg = 30 "Amplitude of the sine reference (deg)";
  parameter Real ref_gait = 0 "1: follow the gait curve instead of the sine";
  parameter Pneumo.Types.Time gait_period = 2 "Duration of one gait cycle on the rig";
  parameter Pneumo.Types.Mass load_mass = 0 "Load at the end of the shank";
  parameter String gaitFile = "knee_gait.csv" "Gait curve (see examples/paper/gait/README.md)";
  final parameter Real deg = Pneumo.Constants.pi/180 "One degree in radians";
  model RigWithHoses "KneeRig (see KneeRig.mo) with a hose between each valve's port A and its muscle"
    parameter Pneumo.Types.Length L_hose = 1 "Length of each hose";
    parameter Pneumo.Types.Length d_hose = 4e-3 "Inner diameter of the hoses";
    parameter Integer N_hose = 10 "Segments per hose";
    parameter Real h_hose(unit = "W/(m2.K)") = 24 "Gas-wall heat transfer coefficient of the hoses";
    parameter Pneumo.Types.AbsolutePressure p_supply = 7e5 "Supply pressure (6 bar gauge, the muscles' rating)";
    parameter Pneumo.Types.Mass load_mass = 0 "Load hung at the end of the shank (the seed's Table 4: 1-4 kg)";
    parameter Pneumo.Types.Length r = 0.03 "Pulley radius (seed: 30 mm)";
    parameter Pneumo.Types.Angle theta_start = 10*Pneumo.Constants.pi/180 "Initial knee angle";
    parameter Real eps_flexor0(unit = "1") = -0.03 "Flexor contraction at theta = 0 (negative: pre-stretched)";
    parameter Real eps_extensor0(unit = "1") = 0.15 "Extensor contraction at theta = 0";
    parameter Pneumo.Types.AbsolutePressure p_muscle_start = 2.5e5 "Initial pressure of both muscles";
    parameter Pneumo.Types.Mass m_end = 0.05 "End fitting between muscle and cable (with the force sensor)";
    parameter Boolean streamTemperature = flexor.thermo <> Pneumo.Types.Thermo.Isothermal or extensor.thermo <> Pneumo.Types.Thermo.Isothermal
      "= true: the valve paths take their upstream temperature from the arriving gas (the library default); = false, the default while both muscles are isothermal: from the supply when filling and from the muscle when venting, the only temperatures such a rig has, without the algebraic loop of the valves' stream mixing";
    Pneumo.Interfaces.RealInput u_flexor "Flexor valve command (V)";
    Pneumo.Interfaces.RealInput u_extensor "Extensor valve command (V)";
    Pneumo.Interfaces.RealOutput theta_meas "Measured knee angle (rad)";
    Pneumo.Interfaces.RealOutput p_flexor_meas "Measured flexor pressure (Pa, absolute)";
    Pneumo.Interfaces.RealOutput p_extensor_meas "Measured extensor pressure (Pa, absolute)";
    Pneumo.Interfaces.RealOutput f_flexor_meas "Measured flexor cable force (N)";
    Pneumo.Interfaces.RealOutput f_extensor_meas "Measured extensor cable force (N)";
    // Air supply and exhaust
    Pneumo.Sources.FixedPressure supply(p = p_supply) "Compressed-air supply";
    Pneumo.Sources.Atmosphere exhaust "Valve exhausts";
    Pneumo.Valves.ProportionalValve53As33 valveF(
      pathPA(useStreamTemperature = streamTemperature, T = supply.T),
      pathAR(useStreamTemperature = streamTemperature, T = flexor.T_start)) "Flexor valve (MPYE-5-M5-010-B)";
    Pneumo.Valves.ProportionalValve53As33 valveE(
      pathPA(useStreamTemperature = streamTemperature, T = supply.T),
      pathAR(useStreamTemperature = streamTemperature, T = extensor.T_start)) "Extensor valve (MPYE-5-M5-010-B)";
    // Hoses: port_b (the pressure of the last segment) at the valve, port_a (a momentum cell) at the muscle
    Pneumo.Lines.Hose hoseF(N = N_hose, L = L_hose, d = d_hose, h_wall = h_hose, p_start = p_muscle_start, T_start = flexor.T_start) "Flexor hose";
    Pneumo.Lines.Hose hoseE(N = N_hose, L = L_hose, d = d_hose, h_wall = h_hose, p_start = p_muscle_start, T_start = extensor.T_start) "Extensor hose";
    // Muscles, fixed to the thigh at flange_a
    Pneumo.Actuators.Muscle flexor(p_start = p_muscle_start) "Flexor DMSP-20-200N";
    Pneumo.Actuators.Muscle extensor(p_start = p_muscle_start) "Extensor DMSP-20-200N";
    Pneumo.Mechanics.Translational.Fixed thighF "Flexor anchor on the thigh";
    Pneumo.Mechanics.Translational.Fixed thighE "Extensor anchor on the thigh";
    Pneumo.Sensors.ForceSensor forceF "Flexor force sensor (0-300 N)";
    Pneumo.Sensors.ForceSensor forceE "Extensor force sensor (0-300 N)";
    // End fittings: they start at rest where the cable carries the muscle's pull (initial
    // equations below). First guess: 0.1 mm beyond the just-taut position (200 N on the cable),
    // so that the cables' taut relation holds at the start values without hinging on rounding
    parameter Pneumo.Types.Length s_pull = 1e-4 "Cable stretch of the first guess";
    Pneumo.Mechanics.Translational.Mass endF(m = m_end, s(fixed = false), s_start = -eps_flexor0*flexor.L0 - r*theta_start - s_pull) "Flexor end fitting";
    Pneumo.Mechanics.Translational.Mass endE(m = m_end, s(fixed = false), s_start = -eps_extensor0*extensor.L0 + r*theta_start - s_pull) "Extensor end fitting";
    // Cables on the knee pulley: taut exactly at the geometry above
    Pneumo.Mechanics.CablePulley cableF(r = r, sense = 1, s_taut = -eps_flexor0*flexor.L0) "Flexor cable";
    Pneumo.Mechanics.CablePulley cableE(r = r, sense = -1, s_taut = -eps_extensor0*extensor.L0) "Extensor cable";
    Pneumo.Mechanics.Shank shank(m_load = load_mass, phi_start = theta_start) "Shank and foot with the load";
    Pneumo.Sensors.AngleSensor encoder "17-bit encoder";
    Pneumo.Sensors.PressureSensor pressureF "Flexor pressure sensor";
    Pneumo.Sensors.PressureSensor pressureE "Extensor pressure sensor";
  initial equation
    // Released from rest with each muscle, end fitting and cable in balance (without it the
    // fittings would start with the muscles' full pull on them and ring against the cables)
    endF.a = 0;
    endE.a = 0;
  equation
    // Pneumatics
    connect(supply.port, valveF.port_P);
    connect(supply.port, valveE.port_P);
    connect(valveF.port_R, exhaust.port);
    connect(valveE.port_R, exhaust.port);
    connect(valveF.port_A, hoseF.port_b);
    connect(hoseF.port_a, flexor.port);
    connect(valveE.port_A, hoseE.port_b);
    connect(hoseE.port_a, extensor.port);
    connect(u_flexor, valveF.u);
    connect(u_extensor, valveE.u);
    // Muscle, force sensor, end fitting, cable, pulley
    connect(thighF.flange, flexor.flange_a);
    connect(flexor.flange_b, forceF.flange_a);
    connect(forceF.flange_b, endF.flange_a);
    connect(endF.flange_b, cableF.flange_a);
    connect(thighE.flange, extensor.flange_a);
    connect(extensor.flange_b, forceE.flange_a);
    connect(forceE.flange_b, endE.flange_a);
    connect(endE.flange_b, cableE.flange_a);
    connect(cableF.flange_b, shank.flange);
    connect(cableE.flange_b, shank.flange);
    // Sensors
    connect(shank.flange, encoder.flange);
    connect(flexor.port, pressureF.port);
    connect(extensor.port, pressureE.port);
    connect(encoder.phi, theta_meas);
    connect(pressureF.p, p_flexor_meas);
    connect(pressureE.p, p_extensor_meas);
    connect(forceF.f, f_flexor_meas);
    connect(forceE.f, f_extensor_meas);
  end RigWithHoses;
  RigWithHoses rig(L_hose = L_hose, N_hose = N_hose, load_mass = load_mass, theta_start = (ref_offset_deg - ref_amp_deg)*deg);
  Pneumo.Control.AntagonisticAllocation alloc(r = rig.r, kF = 1.8e-3, p_mean = 4e5, kv = 5e-5);
  Real phase(unit = "1") "Position in the gait cycle, 0-1";
  Real theta_d(unit = "rad") "Reference angle";
  Real dtheta_d(unit = "rad/s") "Reference angular velocity";
  Real ddtheta_d(unit = "rad/s2") "Reference angular acceleration";
  Real theta_deg "Measured knee angle (deg)";
  Real theta_d_deg "Reference knee angle (deg)";
  Pneumo.Control.SampledEPSMC ctrl(J = rig.shank.J, Kp = 575.5, H = 66.18, I = 24.54, Gamma = 87.24, phi = 0.05, u_max = 40, Ts = 1e-3, p_start = (ref_offset_deg - ref_amp_deg)*deg) "KneeRigEPSMC's controller and gains";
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
  // KneeRigLoop: torque command to valve voltages, pressures read as they are
  connect(alloc.u_flexor, rig.u_flexor);
  connect(alloc.u_extensor, rig.u_extensor);
  alloc.p_flexor = rig.p_flexor_meas;
  alloc.p_extensor = rig.p_extensor_meas;
  // KneeRigEPSMC: the controller
  ctrl.r = theta_d;
  ctrl.dr = dtheta_d;
  ctrl.ddr = ddtheta_d;
  ctrl.y = rig.theta_meas;
  ctrl.dy = rig.shank.w;
  ctrl.tau_model = rig.shank.tau_gravity - rig.shank.tau_friction;
  alloc.tau = ctrl.u;
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
end KneeRigHoses;
