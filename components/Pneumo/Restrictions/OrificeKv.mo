within Pneumo.Restrictions;
model OrificeKv "ISO 6358-1 restriction parametrised by a flow coefficient Kv (m3/h of water at 1 bar drop), matched to the VDI/VDE 2173 gas flow at the ISO nominal point"
  extends Pneumo.Restrictions.OrificeISO6358(C = Kv*514/3600*rho_N*sqrt((p1_nominal - p2_nominal)/1e5*(p2_nominal/1e5)/(rho_N*T_nominal))/(Medium.rho0*p1_nominal*sqrt(Medium.T0/T_nominal)*(1 - ((p2_nominal/p1_nominal - b)/(1 - b))^2)^subsonicIndex));
  parameter Real Kv(unit = "m3/h", min = 0) = 0.085
    "Flow coefficient (0.085 m3/h gives C = 3.93e-9 m3/(s.Pa), about the MPYE-5-M5-010-B path; an example value, not a datasheet one)";
  parameter Pneumo.Types.AbsolutePressure p1_nominal = 7e5
    "Upstream absolute pressure where the Kv and ISO 6358 laws are matched (6 bar gauge)";
  parameter Pneumo.Types.AbsolutePressure p2_nominal = 6e5
    "Downstream absolute pressure where the laws are matched (1 bar drop)";
  parameter Pneumo.Types.Temperature T_nominal = Medium.T0
    "Upstream temperature where the laws are matched (20 degC)";
  parameter Pneumo.Types.Density rho_N = 1.293
    "Density of air at the normal state of the Kv gas formula (0 degC, 101325 Pa; VDI/VDE 2173)";
end OrificeKv;
