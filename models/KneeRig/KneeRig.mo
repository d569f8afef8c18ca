/* The knee exoskeleton of the seed paper, built from library parts.

   A 7 bar (absolute) supply feeds two FESTO MPYE-5-M5-010-B proportional
   valves (Pneumo.Valves.ProportionalValve53As33), each filling and venting one
   FESTO DMSP-20-200N muscle (Pneumo.Actuators.Muscle, Tondu-Lopez force,
   isothermal chamber; the valve paths then take their upstream temperature
   from the supply or the muscle, see streamTemperature). Each muscle is fixed to the thigh at one end; at the
   other a small end fitting (50 g) carries a force sensor and a 3 mm steel
   cable wound on the 30 mm pulley at the knee. The flexor cable turns the
   knee towards flexion (+theta), the extensor towards extension. The shank
   and foot of a 1.8 m, 75 kg wearer (Winter's table) swing about the knee,
   with the thigh vertical: theta = 0 is full extension, gravity extends the
   knee. A 17-bit encoder measures the angle.

   Geometry: the flexor is pre-stretched 3 % at theta = 0 and contracts by
   r theta / L0 as the knee flexes; the extensor is 15 % contracted (its cable
   slack until it pressurises) at theta = 0 and relaxes as the knee flexes.
   Over 10-70 deg both stay within -5 % (the datasheet's largest
   pre-tension) and the 25 % stroke.

   Inputs: the two valve voltages (0-10 V, 5 V closed). Outputs: the measured
   angle, the two muscle pressures and the two cable forces. Stop time 10 s.

   The muscle pair with its valves, sensors and cables is KneeRigParts.JointDrive
   (KneeRigParts.mo); this model puts it on the shank.
   Replaceable: the valve model (Valve) and the muscle model (MuscleModel) of
   both sides; a variant is a short class, e.g. the DMSP-10 rig
     model KneeRigDMSP10 = KneeRig(redeclare model MuscleModel =
       Pneumo.Actuators.Muscle(data = Pneumo.Actuators.Data.DMSP10_200N()));
   (docs/components.md, "Rig variants"). */
model KneeRig "Knee exoskeleton: supply, two MPYE valves, two DMSP-20 muscles on a 30 mm pulley, shank with a load; valve and muscle models replaceable"
  extends KneeRigParts.JointDrive;
  parameter Pneumo.Types.Mass load_mass = 0 "Load hung at the end of the shank (the seed's Table 4: 1-4 kg)";
  Pneumo.Mechanics.Shank shank(m_load = load_mass, phi_start = theta_start) "Shank and foot with the load";
equation
  // The drive's pulley, with its encoder, turns the knee
  connect(joint, shank.flange);
  annotation(experiment(StartTime = 0, StopTime = 10, Interval = 0.01, Tolerance = 1e-6));
end KneeRig;
