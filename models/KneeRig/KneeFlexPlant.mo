/* The knee rig of KneeRig.mo written as a smooth, event-free, index-1 DAE for direct collocation
   (pneumo optimize), and simulated as is to replay what the optimiser designs.

   Same supply (7 bar absolute), valves (MPYE-5-M5-010-B), muscles (DMSP-20-200N), pulley
   (30 mm), muscle geometry (flexor -3 %, extensor 15 % contraction at theta = 0) and shank
   (1.8 m, 75 kg wearer) as KneeRig, with four simplifications that remove every event and
   every non-smooth switch (KneeFlexParts): a static spool and a smooth dead band in the valves,
   a smooth ISO 6358-1 law in their paths, a smooth gauge pressure and no end stop in the
   muscles (the stroke is a constraint of the problems), and taut, inextensible cables (the 50 g
   end fittings are left out: 4.5e-5 kg.m2 at the pulley against 0.48 kg.m2 of shank).

   Orientation: seated by default (theta_down = pi/2, thigh horizontal; theta = 0 is the leg
   held horizontal, gravity flexes the knee). Standing (theta_down = 0) the flexor cannot
   reach 90 deg: it would need 401 N at 20.6 % contraction, the DMSP-20 gives 216 N there at
   6 bar gauge (Tondu-Lopez), so the 0-90 deg flexion problems are posed seated; the gait
   problem is posed standing (its range is 4-62 deg).

   Start: at rest at theta_start, in static balance. The muscle that does not carry the gravity
   torque holds p_bias gauge; the other one the pressure that balances the torques (solved in
   closed form from the Tondu-Lopez law below). Inputs: the two valve commands, 0-10 V, 5 V
   closed. Air drawn from the supply is integrated in airUsed, air let out in airVented. */
model KneeFlexPlant "Knee rig for trajectory optimisation: smooth, event-free, index 1; valve commands in"
  input Real uF(start = 5, min = 0, max = 10, unit = "V", nominal = 5) "Flexor valve command (5 V closed)";
  input Real uE(start = 5, min = 0, max = 10, unit = "V", nominal = 5) "Extensor valve command (5 V closed)";
  // Declared first so that they are columns 2-5 of a result table (KneeFlexReplay reads them)
  Pneumo.Types.Angle theta "Knee angle";
  Pneumo.Types.AngularVelocity omega "Knee angular velocity";
  parameter Pneumo.Types.AbsolutePressure p_supply = 7e5 "Supply pressure (6 bar gauge, the muscles' rating)";
  parameter Pneumo.Types.Length r = 0.03 "Pulley radius";
  parameter Real eps_flexor0(unit = "1") = -0.03 "Flexor contraction at theta = 0 (negative: pre-stretched)";
  parameter Real eps_extensor0(unit = "1") = 0.15 "Extensor contraction at theta = 0";
  parameter Pneumo.Types.Angle theta_down = Pneumo.Constants.pi/2 "Knee angle at which the shank hangs down: pi/2 seated, 0 standing";
  parameter Pneumo.Types.Mass load_mass = 0 "Load at the end of the shank";
  parameter Pneumo.Types.Angle theta_start = 0 "Initial knee angle (at rest)";
  parameter Pneumo.Types.Pressure p_bias = 0.2e5 "Gauge pressure of the muscle that does not carry gravity at the start";
  parameter Pneumo.Types.AbsolutePressure p_ambient = 101325 "Ambient pressure";
  // Static balance at the start: r (T_F - T_E) + tau_g = 0, T = A P k(eps) (Tondu-Lopez)
  final parameter Real A_TL(unit = "m2") = Pneumo.Constants.pi*flexor.data.r0^2 "Tondu-Lopez area pi r0^2";
  final parameter Real kF0(unit = "1") = flexor.a_TL*(1 - flexor.data.k_TL*(eps_flexor0 + r*theta_start/flexor.L0))^2 - flexor.b_TL
    "Tondu-Lopez factor of the flexor at the start";
  final parameter Real kE0(unit = "1") = extensor.a_TL*(1 - extensor.data.k_TL*(eps_extensor0 - r*theta_start/extensor.L0))^2 - extensor.b_TL
    "Tondu-Lopez factor of the extensor at the start";
  final parameter Pneumo.Types.Torque tau_g0 = -shank.mgl*sin(theta_start - theta_down) "Gravity torque at the start";
  final parameter Pneumo.Types.Pressure gF0 = if tau_g0 >= 0 then p_bias else (A_TL*p_bias*kE0 - tau_g0/r)/(A_TL*kF0)
    "Flexor gauge pressure (in the force law) at the start";
  final parameter Pneumo.Types.Pressure gE0 = if tau_g0 >= 0 then (A_TL*p_bias*kF0 + tau_g0/r)/(A_TL*kE0) else p_bias
    "Extensor gauge pressure (in the force law) at the start";
  // Absolute pressures whose smoothed gauge pressure is gF0, gE0
  final parameter Pneumo.Types.AbsolutePressure pF0 = p_ambient + gF0 - flexor.dp_smooth^2/(4*gF0) "Flexor start pressure";
  final parameter Pneumo.Types.AbsolutePressure pE0 = p_ambient + gE0 - extensor.dp_smooth^2/(4*gE0) "Extensor start pressure";
  Pneumo.Sources.FixedPressure supply(p = p_supply) "Compressed-air supply";
  Pneumo.Sources.FixedPressure exhaust(p = p_ambient) "Valve exhausts";
  KneeFlexParts.Valve valveF "Flexor valve";
  KneeFlexParts.Valve valveE "Extensor valve";
  KneeFlexParts.Muscle flexor(p_start = pF0, p_ambient = p_ambient) "Flexor DMSP-20-200N";
  KneeFlexParts.Muscle extensor(p_start = pE0, p_ambient = p_ambient) "Extensor DMSP-20-200N";
  Pneumo.Mechanics.Translational.Fixed thighF "Flexor anchor on the thigh";
  Pneumo.Mechanics.Translational.Fixed thighE "Extensor anchor on the thigh";
  KneeFlexParts.Cable cableF(r = r, sense = 1, s_taut = -eps_flexor0*flexor.L0) "Flexor cable";
  KneeFlexParts.Cable cableE(r = r, sense = -1, s_taut = -eps_extensor0*extensor.L0) "Extensor cable";
  Pneumo.Mechanics.Shank shank(m_load = load_mass, theta_down = theta_down, phi_start = theta_start) "Shank and foot";
  Real airUsed(start = 0, fixed = true, unit = "kg", nominal = 1e-3) "Air drawn from the supply since the start";
  Real airVented(start = 0, fixed = true, unit = "kg", nominal = 1e-3) "Air let out to the exhaust since the start (negative: drawn in)";
equation
  connect(supply.port, valveF.port_P);
  connect(supply.port, valveE.port_P);
  connect(valveF.port_R, exhaust.port);
  connect(valveE.port_R, exhaust.port);
  connect(valveF.port_A, flexor.port);
  connect(valveE.port_A, extensor.port);
  valveF.u = uF;
  valveE.u = uE;
  connect(thighF.flange, flexor.flange_a);
  connect(flexor.flange_b, cableF.flange_a);
  connect(thighE.flange, extensor.flange_a);
  connect(extensor.flange_b, cableE.flange_a);
  connect(cableF.flange_b, shank.flange);
  connect(cableE.flange_b, shank.flange);
  theta = shank.phi;
  omega = shank.w;
  // The supply port's flow is positive into the supply
  der(airUsed) = -supply.port.m_flow;
  der(airVented) = exhaust.port.m_flow;
  annotation(experiment(StartTime = 0, StopTime = 2, Interval = 0.01, Tolerance = 1e-6));
end KneeFlexPlant;
