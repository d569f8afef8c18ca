/* The knee-rig plant for code generation and co-simulation: the valve voltages
   are top-level inputs (5 V at rest), the sensor signals top-level outputs. */
model KneeRigPlant "Knee rig plant: valve voltages in, sensor signals out"
  input Real u_flexor(start = 5) "Flexor valve command (V)";
  input Real u_extensor(start = 5) "Extensor valve command (V)";
  output Real theta "Measured knee angle (rad)";
  output Real p_flexor "Flexor pressure (Pa)";
  output Real p_extensor "Extensor pressure (Pa)";
  output Real f_flexor "Flexor cable force (N)";
  output Real f_extensor "Extensor cable force (N)";
  KneeRig rig;
equation
  rig.u_flexor = u_flexor;
  rig.u_extensor = u_extensor;
  theta = rig.theta_meas;
  p_flexor = rig.p_flexor_meas;
  p_extensor = rig.p_extensor_meas;
  f_flexor = rig.f_flexor_meas;
  f_extensor = rig.f_extensor_meas;
  annotation(experiment(StartTime = 0, StopTime = 10, Interval = 0.01, Tolerance = 1e-6));
end KneeRigPlant;
