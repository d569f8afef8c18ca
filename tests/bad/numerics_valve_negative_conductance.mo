// Bad input: a proportional valve with a negative sonic conductance.
// run: check
// exit: 1
// stderr: numerics_valve_negative_conductance.mo:8:51: error: parameter 'valve.C' = -4e-09 is below its minimum 0: give it a value of at least 0
model M
  Pneumo.Sources.FixedPressure supply(p = 7e5);
  Pneumo.Sources.Atmosphere atmosphere;
  Pneumo.Valves.ProportionalValve53As33 valve(C = -4e-9);
  Pneumo.Chambers.Volume tank(V = 1e-4);
equation
  connect(supply.port, valve.port_P);
  connect(valve.port_R, atmosphere.port);
  connect(valve.port_A, tank.ports[1]);
  valve.u = 7;
end M;
