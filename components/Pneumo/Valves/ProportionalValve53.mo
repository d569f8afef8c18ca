within Pneumo.Valves;
model ProportionalValve53 "5/3 closed-centre proportional valve (FESTO MPYE-5 type): supply P, work ports A and B, exhaust R; four metered ISO 6358-1 paths"
  extends Pneumo.Valves.PartialProportionalValve;
  Pneumo.Interfaces.GasPort port_P "Supply (port 1)";
  Pneumo.Interfaces.GasPort port_A "Work port A (port 4; fed at u > 5 V)";
  Pneumo.Interfaces.GasPort port_B "Work port B (port 2; fed at u < 5 V)";
  Pneumo.Interfaces.GasPort port_R "Exhaust (ports 3 and 5, joined)";
  Pneumo.Restrictions.VariableOrificeISO6358 pathPA(redeclare package Medium = Medium, C = C, b = b, subsonicIndex = subsonicIndex) "Supply to A";
  Pneumo.Restrictions.VariableOrificeISO6358 pathAR(redeclare package Medium = Medium, C = C, b = b, subsonicIndex = subsonicIndex) "A to exhaust";
  Pneumo.Restrictions.VariableOrificeISO6358 pathPB(redeclare package Medium = Medium, C = C, b = b, subsonicIndex = subsonicIndex) "Supply to B";
  Pneumo.Restrictions.VariableOrificeISO6358 pathBR(redeclare package Medium = Medium, C = C, b = b, subsonicIndex = subsonicIndex) "B to exhaust";
equation
  connect(port_P, pathPA.port_a);
  connect(pathPA.port_b, port_A);
  connect(port_A, pathAR.port_a);
  connect(pathAR.port_b, port_R);
  connect(port_P, pathPB.port_a);
  connect(pathPB.port_b, port_B);
  connect(port_B, pathBR.port_a);
  connect(pathBR.port_b, port_R);
  pathPA.u = a_plus;
  pathBR.u = a_plus;
  pathPB.u = a_minus;
  pathAR.u = a_minus;
end ProportionalValve53;
