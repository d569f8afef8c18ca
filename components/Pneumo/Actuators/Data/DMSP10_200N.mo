within Pneumo.Actuators.Data;
record DMSP10_200N "Geometry and static force fit of the FESTO DMSP-10-200N fluidic muscle (10 mm inner diameter, 200 mm nominal length); the same fields as DMSP20_200N, so it can replace it"
  parameter Pneumo.Types.Length r0 = 0.005 "Inner radius of the relaxed tube (FESTO: 10 mm inner diameter)";
  parameter Pneumo.Types.Length L0 = 0.200 "Nominal length, relaxed and unpressurised (200 mm, within the DMSP-10's 40-9000 mm)";
  parameter Real alpha0(unit = "rad") = 23.07*3.14159265358979/180
    "Braid angle of the relaxed muscle: 630 N at zero contraction and 8 bar gauge (see the record's documentation)";
  parameter Real k_TL(unit = "1") = 1.490 "Tondu-Lopez correction factor k: zero force at 25 % contraction";
  parameter Real eps_max(unit = "1") = 0.25 "Largest contraction, the stroke (FESTO datasheet: up to 25 % of the nominal length)";
  parameter Real pretension_max(unit = "1") = 0.05 "Largest permitted pre-stretch (assumed as for the DMSP-20 record; verify on the DMSP-10 datasheet)";
  parameter Pneumo.Types.AbsolutePressure p_gauge_max = 8e5 "Largest operating gauge pressure (FESTO DMSP-10: 0 to 8 bar)";
  parameter Pneumo.Types.Volume V_dead = 1.5e-6
    "Dead volume of the end fittings and the supply port (1.5 cm3: an estimate, verify on the part)";
  annotation(Documentation(info = "From the FESTO datasheet: 10 mm inner diameter, theoretical maximum force 630 N (at zero contraction and the largest pressure, 8 bar gauge), largest contraction 25 % of the nominal length. The fit is the DMSP-20's: alpha0 solves pi r0^2 p (a - b) = 630 N with a = 3/tan(alpha0)^2, b = 1/sin(alpha0)^2 (a - b = 10.03, alpha0 = 23.07 deg, a = 16.54, b = 6.51); k_TL = (1 - sqrt(b/a))/0.25 puts the Tondu-Lopez force's zero at the end of the stroke. Assumed, not from the datasheet: the pre-stretch limit and the dead volume."));
end DMSP10_200N;
