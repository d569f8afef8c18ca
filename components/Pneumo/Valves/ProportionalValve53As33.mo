within Pneumo.Valves;
model ProportionalValve53As33 "The 5/3 proportional valve used as a 3/3 valve (work port B plugged), as for a muscle: supply P, work port A, exhaust R; two metered ISO 6358-1 paths"
  extends Pneumo.Valves.PartialProportionalValve;
  Pneumo.Interfaces.GasPort port_P "Supply (port 1)";
  Pneumo.Interfaces.GasPort port_A "Work port A (port 4; fed at u > 5 V, vented at u < 5 V)";
  Pneumo.Interfaces.GasPort port_R "Exhaust (port 5)";
  Pneumo.Restrictions.VariableOrificeISO6358 pathPA(redeclare package Medium = Medium, C = C, b = b, subsonicIndex = subsonicIndex) "Supply to A";
  Pneumo.Restrictions.VariableOrificeISO6358 pathAR(redeclare package Medium = Medium, C = C, b = b, subsonicIndex = subsonicIndex) "A to exhaust";
equation
  connect(port_P, pathPA.port_a);
  connect(pathPA.port_b, port_A);
  connect(port_A, pathAR.port_a);
  connect(pathAR.port_b, port_R);
  pathPA.u = a_plus;
  pathAR.u = a_minus;
end ProportionalValve53As33;
