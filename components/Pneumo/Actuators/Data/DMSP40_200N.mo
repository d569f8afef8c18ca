within Pneumo.Actuators.Data;
record DMSP40_200N "Geometry and static force fit of the FESTO DMSP-40-200N fluidic muscle (40 mm inner diameter, 200 mm nominal length); the same fields as DMSP20_200N, so it can replace it"
  parameter Pneumo.Types.Length r0 = 0.020 "Inner radius of the relaxed tube (FESTO: 40 mm inner diameter)";
  parameter Pneumo.Types.Length L0 = 0.200 "Nominal length, relaxed and unpressurised (200 mm, within the DMSP-40's 120-9000 mm)";
  parameter Real alpha0(unit = "rad") = 25.3*3.14159265358979/180
    "Braid angle of the relaxed muscle: 6000 N at zero contraction and 6 bar gauge (see the record's documentation)";
  parameter Real k_TL(unit = "1") = 1.446 "Tondu-Lopez correction factor k: zero force at 25 % contraction";
  parameter Real eps_max(unit = "1") = 0.25 "Largest contraction, the stroke (FESTO datasheet: up to 25 % of the nominal length)";
  parameter Real pretension_max(unit = "1") = 0.05 "Largest permitted pre-stretch (FESTO datasheet: pre-tension up to 5 %)";
  parameter Pneumo.Types.AbsolutePressure p_gauge_max = 6e5 "Largest operating gauge pressure (FESTO DMSP-40: 0 to 6 bar)";
  parameter Pneumo.Types.Volume V_dead = 2e-5
    "Dead volume of the end fittings and the supply port (20 cm3: an estimate, four times the DMSP-20's; verify on the part)";
  annotation(Documentation(info = "From the FESTO datasheet: 40 mm inner diameter, theoretical maximum force 6000 N (at zero contraction and 6 bar gauge), largest contraction 25 % of the nominal length. 6000 N on four times the DMSP-20's cross-section is the DMSP-20's force per area, so alpha0 = 25.3 deg and k_TL = 1.446 are the DMSP-20's fit (a - b = 7.96). Assumed, not from the datasheet: the dead volume."));
end DMSP40_200N;
