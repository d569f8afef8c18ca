/* A small dead volume behind a valve: 0.2 cm3 (a fitting and a short hose) between a valve
   from a 7 bar supply, opening over 20 ms from t = 10 ms, and an outlet restriction to the
   atmosphere. The pressure follows the opening quasi-statically: linearised, its time
   constant V / (R T (dm_in/dp + dm_out/dp)) is a fraction of a millisecond (the outlet alone
   gives V / (R T C rho0) = 1 ms when choked, less when subsonic), below the 1 ms step. So
   explicit Euler at 1 ms oscillates and diverges, while an L-stable implicit scheme damps
   the mode and follows the slow opening (tests/codegen). */
model DeadVolume "0.2 cm3 dead volume between a valve from a 7 bar supply and an outlet to the atmosphere"
  Pneumo.Sources.FixedPressure supply(p = 7e5) "Supply, 7 bar absolute";
  Pneumo.Restrictions.VariableOrificeISO6358 valve(C = 4e-9, b = 0.3, subsonicIndex = 0.5) "The valve";
  Pneumo.Chambers.Volume dead(V = 2e-7, p_start = 101325) "Dead volume, 0.2 cm3, at ambient pressure at the start";
  Pneumo.Restrictions.OrificeISO6358 outlet(C = 2e-9, b = 0.3, subsonicIndex = 0.5) "Outlet restriction";
  Pneumo.Sources.Atmosphere atmosphere "Ambient air";
equation
  // The valve opens linearly from t = 10 ms to t = 30 ms
  valve.u = min(max((time - 0.01)/0.02, 0), 1);
  connect(supply.port, valve.port_a);
  connect(valve.port_b, dead.ports[1]);
  connect(dead.ports[1], outlet.port_a);
  connect(outlet.port_b, atmosphere.port);
  annotation(experiment(StartTime = 0, StopTime = 0.1, Interval = 0.001, Tolerance = 1e-8));
end DeadVolume;
