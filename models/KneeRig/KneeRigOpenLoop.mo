/* The knee rig with fixed valve commands: the flexor valve opens to 7 V (filling)
   for 1 s from t = 0.5 s, then both valves close; the knee flexes and settles
   where the muscle torques balance gravity. Stop time 5 s. */
model KneeRigOpenLoop "Knee rig, open loop: a flexor fill pulse"
  KneeRig rig;
equation
  rig.u_flexor = if time >= 0.5 and time < 1.5 then 7 else 5;
  rig.u_extensor = 5;
  annotation(experiment(StartTime = 0, StopTime = 5, Interval = 0.005, Tolerance = 1e-6));
end KneeRigOpenLoop;
