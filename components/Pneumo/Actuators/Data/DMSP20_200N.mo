within Pneumo.Actuators.Data;
record DMSP20_200N "Geometry and static force fit of the FESTO DMSP-20-200N fluidic muscle (20 mm inner diameter, 200 mm nominal length)"
  parameter Pneumo.Types.Length r0 = 0.010 "Inner radius of the relaxed tube (FESTO: 20 mm inner diameter)";
  parameter Pneumo.Types.Length L0 = 0.200 "Nominal length, relaxed and unpressurised (FESTO DMSP-20-200N: 200 mm)";
  parameter Real alpha0(unit = "rad") = 25.3*3.14159265358979/180
    "Braid angle of the relaxed muscle (Tondu-Lopez fit to the DMSP-20, docs/physics.md: 25.3 deg)";
  parameter Real k_TL(unit = "1") = 1.446
    "Tondu-Lopez correction factor k (fit: zero force at 25 % contraction, docs/physics.md)";
  parameter Real eps_max(unit = "1") = 0.25 "Largest contraction, the stroke (FESTO datasheet: up to 25 % of the nominal length)";
  parameter Real pretension_max(unit = "1") = 0.05 "Largest permitted pre-stretch (FESTO datasheet: pre-tension up to 5 %)";
  parameter Pneumo.Types.AbsolutePressure p_gauge_max = 6e5 "Largest operating gauge pressure (FESTO DMSP-20: 0 to 6 bar)";
  parameter Pneumo.Types.Volume V_dead = 5e-6
    "Dead volume of the end fittings and the supply port (5 cm3: an estimate, verify on the part)";
  annotation(Documentation(info = "Tondu-Lopez a = 3/tan(alpha0)^2 = 13.44 and b = 1/sin(alpha0)^2 = 5.48 follow from alpha0; with r0 they give 1500 N at zero contraction and 6 bar gauge, the datasheet's theoretical maximum force."));
end DMSP20_200N;
