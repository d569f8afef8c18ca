/* The parts of the knee rig that a rig with more joints repeats, in a package so that they are
   not taken for models on their own. */
package KneeRigParts "Parts of the knee rig: the muscle pair that drives one joint"
  /* One joint's drive, as on the seed's knee exoskeleton: a supply and two MPYE proportional
     valves (Valve) filling and venting two antagonistic muscles (MuscleModel), each fixed at
     flange_a to the proximal segment and pulling, through a force sensor, a small end fitting
     and a 3 mm steel cable, on the pulley of radius r at the joint (flange joint). The flexor
     cable turns the joint towards +theta, the extensor towards -theta.

     Geometry: the flexor has the contraction eps_flexor0 at theta = 0 and contracts by
     r theta / L0 as the joint flexes; the extensor has eps_extensor0 and relaxes as it flexes.
     Both cables are just taut at theta_start, the end fittings at rest in balance there.
     Inputs: the two valve voltages (0-10 V, 5 V closed). Outputs: the joint angle (a 17-bit
     encoder), the two muscle pressures and the two cable forces. KneeRig is this drive on the shank; LegRig has two of them.
     With useHoses = true a hose (Pneumo.Lines.Hose: L_hose, d_hose, N_hose segments, wall heat
     transfer h_hose) sits between each valve's port A and its muscle (KneeRigHoses.mo). */
  model JointDrive "Muscle pair driving one joint: supply, two MPYE valves, two muscles, force sensors, end fittings and cables on the joint's pulley; valve and muscle models replaceable, hoses optional"
    replaceable model Valve = Pneumo.Valves.ProportionalValve53As33 constrainedby Pneumo.Valves.ProportionalValve53As33
      "Valve of each muscle: a 3/3 proportional valve with ports P, A, R and the paths pathPA, pathAR (FESTO MPYE-5-M5-010-B)";
    replaceable model MuscleModel = Pneumo.Actuators.Muscle constrainedby Pneumo.Actuators.Muscle
      "Model of both muscles (FESTO DMSP-20-200N; another data set or force law by redeclaration)";
    parameter Pneumo.Types.AbsolutePressure p_supply = 7e5 "Supply pressure (6 bar gauge, the muscles' rating)";
    parameter Pneumo.Types.Length r = 0.03 "Pulley radius (seed: 30 mm)";
    parameter Pneumo.Types.Angle theta_start = 10*Pneumo.Constants.pi/180 "Initial joint angle";
    parameter Real eps_flexor0(unit = "1") = -0.03 "Flexor contraction at theta = 0 (negative: pre-stretched)";
    parameter Real eps_extensor0(unit = "1") = 0.15 "Extensor contraction at theta = 0";
    parameter Pneumo.Types.AbsolutePressure p_muscle_start = 2.5e5 "Initial pressure of both muscles";
    parameter Pneumo.Types.Mass m_end = 0.05 "End fitting between muscle and cable (with the force sensor)";
    parameter Boolean streamTemperature = flexor.thermo <> Pneumo.Types.Thermo.Isothermal or extensor.thermo <> Pneumo.Types.Thermo.Isothermal
      "= true: the valve paths take their upstream temperature from the arriving gas (the library default); = false, the default while both muscles are isothermal: from the supply when filling and from the muscle when venting, the only temperatures such a rig has, without the algebraic loop of the valves' stream mixing";
    // Hoses between the valves and the muscles (structural: a variant sets useHoses, not --set)
    parameter Boolean useHoses = false "= true: a Pneumo.Lines.Hose between each valve's port A and its muscle (the pressure sensors stay at the muscles)";
    parameter Pneumo.Types.Length L_hose = 1 "Length of each hose (with useHoses)";
    parameter Pneumo.Types.Length d_hose = 4e-3 "Inner diameter of the hoses (with useHoses)";
    parameter Integer N_hose = 10 "Segments per hose (with useHoses; structural)";
    parameter Real h_hose(unit = "W/(m2.K)") = 24 "Gas-wall heat transfer coefficient of the hoses (with useHoses)";
    Pneumo.Interfaces.RealInput u_flexor "Flexor valve command (V)";
    Pneumo.Interfaces.RealInput u_extensor "Extensor valve command (V)";
    Pneumo.Interfaces.RealOutput theta_meas "Measured joint angle (rad)";
    Pneumo.Interfaces.RealOutput p_flexor_meas "Measured flexor pressure (Pa, absolute)";
    Pneumo.Interfaces.RealOutput p_extensor_meas "Measured extensor pressure (Pa, absolute)";
    Pneumo.Interfaces.RealOutput f_flexor_meas "Measured flexor cable force (N)";
    Pneumo.Interfaces.RealOutput f_extensor_meas "Measured extensor cable force (N)";
    // Air supply and exhaust
    Pneumo.Sources.FixedPressure supply(p = p_supply) "Compressed-air supply";
    Pneumo.Sources.Atmosphere exhaust "Valve exhausts";
    Valve valveF(
      pathPA(useStreamTemperature = streamTemperature, T = supply.T),
      pathAR(useStreamTemperature = streamTemperature, T = flexor.T_start)) "Flexor valve (MPYE-5-M5-010-B)";
    Valve valveE(
      pathPA(useStreamTemperature = streamTemperature, T = supply.T),
      pathAR(useStreamTemperature = streamTemperature, T = extensor.T_start)) "Extensor valve (MPYE-5-M5-010-B)";
    // Hoses (with useHoses): port_b (the pressure of the last segment) at the valve, port_a (a momentum cell) at the muscle
    Pneumo.Lines.Hose hoseF(N = N_hose, L = L_hose, d = d_hose, h_wall = h_hose, p_start = p_muscle_start, T_start = flexor.T_start) if useHoses "Flexor hose";
    Pneumo.Lines.Hose hoseE(N = N_hose, L = L_hose, d = d_hose, h_wall = h_hose, p_start = p_muscle_start, T_start = extensor.T_start) if useHoses "Extensor hose";
    // Muscles, fixed to the proximal segment at flange_a
    MuscleModel flexor(p_start = p_muscle_start) "Flexor muscle (DMSP-20-200N by default)";
    MuscleModel extensor(p_start = p_muscle_start) "Extensor muscle (DMSP-20-200N by default)";
    Pneumo.Mechanics.Translational.Fixed thighF "Flexor anchor (on the thigh for the knee)";
    Pneumo.Mechanics.Translational.Fixed thighE "Extensor anchor (on the thigh for the knee)";
    Pneumo.Sensors.ForceSensor forceF "Flexor force sensor (0-300 N)";
    Pneumo.Sensors.ForceSensor forceE "Extensor force sensor (0-300 N)";
    // End fittings: they start at rest where the cable carries the muscle's pull (initial
    // equations below). First guess: 0.1 mm beyond the just-taut position (200 N on the cable),
    // so that the cables' taut relation holds at the start values without hinging on rounding
    parameter Pneumo.Types.Length s_pull = 1e-4 "Cable stretch of the first guess";
    Pneumo.Mechanics.Translational.Mass endF(m = m_end, s(fixed = false), s_start = -eps_flexor0*flexor.L0 - r*theta_start - s_pull) "Flexor end fitting";
    Pneumo.Mechanics.Translational.Mass endE(m = m_end, s(fixed = false), s_start = -eps_extensor0*extensor.L0 + r*theta_start - s_pull) "Extensor end fitting";
    // Cables on the joint's pulley: taut exactly at the geometry above
    Pneumo.Mechanics.CablePulley cableF(r = r, sense = 1, s_taut = -eps_flexor0*flexor.L0) "Flexor cable";
    Pneumo.Mechanics.CablePulley cableE(r = r, sense = -1, s_taut = -eps_extensor0*extensor.L0) "Extensor cable";
    Pneumo.Sensors.AngleSensor encoder "17-bit encoder on the joint";
    Pneumo.Interfaces.RotFlange_b joint "The joint's pulley: angle theta (flexion positive) and the torque the two cables put on it";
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
    if useHoses then
      connect(valveF.port_A, hoseF.port_b);
      connect(hoseF.port_a, flexor.port);
      connect(valveE.port_A, hoseE.port_b);
      connect(hoseE.port_a, extensor.port);
    else
      connect(valveF.port_A, flexor.port);
      connect(valveE.port_A, extensor.port);
    end if;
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
    connect(cableF.flange_b, joint);
    connect(cableE.flange_b, joint);
    connect(joint, encoder.flange);
    // Sensors
    connect(flexor.port, pressureF.port);
    connect(extensor.port, pressureE.port);
    connect(encoder.phi, theta_meas);
    connect(pressureF.p, p_flexor_meas);
    connect(pressureE.p, p_extensor_meas);
    connect(forceF.f, f_flexor_meas);
    connect(forceE.f, f_extensor_meas);
  end JointDrive;
end KneeRigParts;
