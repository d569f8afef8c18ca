/* The knee exoskeleton of the seed paper, built from library parts.

   A 7 bar (absolute) supply feeds two FESTO MPYE-5-M5-010-B proportional
   valves (Pneumo.Valves.ProportionalValve53As33), each filling and venting one
   FESTO DMSP-20-200N muscle (Pneumo.Actuators.Muscle, Tondu-Lopez force,
   isothermal chamber; the valve paths then take their upstream temperature
   from the supply or the muscle, see streamTemperature). Each muscle is fixed to the thigh at one end; at the
   other a small end fitting (50 g) carries a force sensor and a 3 mm steel
   cable wound on the 30 mm pulley at the knee. The flexor cable turns the
   knee towards flexion (+theta), the extensor towards extension. The shank
   and foot of a 1.8 m, 75 kg wearer (Winter's table) swing about the knee,
   with the thigh vertical: theta = 0 is full extension, gravity extends the
   knee. A 17-bit encoder measures the angle.

   Geometry: the flexor is pre-stretched 3 % at theta = 0 and contracts by
   r theta / L0 as the knee flexes; the extensor is 15 % contracted (its cable
   slack until it pressurises) at theta = 0 and relaxes as the knee flexes.
   Over 10-70 deg both stay within -5 % (the datasheet's largest
   pre-tension) and the 25 % stroke.

   Inputs: the two valve voltages (0-10 V, 5 V closed). Outputs: the measured
   angle, the two muscle pressures and the two cable forces. Stop time 10 s. */
model KneeRig "Knee exoskeleton: supply, two MPYE valves, two DMSP-20 muscles on a 30 mm pulley, shank with a load"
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
  connect(valveF.port_A, flexor.port);
  connect(valveE.port_A, extensor.port);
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
  annotation(experiment(StartTime = 0, StopTime = 10, Interval = 0.01, Tolerance = 1e-6));
end KneeRig;
