/* A hip and knee exoskeleton: the knee rig's muscle pair (KneeRigParts.JointDrive) twice, an
   array drives[2] (drives[1] at the hip, drives[2] at the knee), on a thigh and shank swinging
   about a fixed hip (Pneumo.Mechanics.Leg, a double pendulum from Winter's table). The hip
   muscles are anchored on the pelvis, the knee muscles on the thigh, each pair on a 30 mm pulley
   at its joint, with the knee rig's geometry and DMSP-20-200N muscles.

   Commands: all four valves closed (5 V) until t_open, then fully open (10 V): every muscle
   fills to the supply pressure, and the leg settles where, at each joint, the flexor's and the
   extensor's torques at that pressure balance gravity:
     (m1 l1c + m2 L1) g sin(theta_hip) = tau_hip + tau_knee,  m2 l2c g sin(theta_hip - theta_knee) = -tau_knee,
   with tau = r (T_flexor - T_extensor) and the Tondu-Lopez tensions at the supply pressure
   (tests/rig checks the rest angles against this balance). The joints carry dampers
   (10 and 3 N.m.s/rad, assumed: the rig's, so that it settles within seconds). Stop time 10 s. */
model LegRig "Hip and knee exoskeleton: two muscle pairs (JointDrive drives[2]) on a thigh and shank, all valves opened at t_open"
  parameter Pneumo.Types.Angle hip_start = 10*Pneumo.Constants.pi/180 "Initial hip flexion";
  parameter Pneumo.Types.Angle knee_start = 10*Pneumo.Constants.pi/180 "Initial knee flexion";
  parameter Pneumo.Types.Time t_open = 0.5 "Time at which all valves open fully";
  KneeRigParts.JointDrive drives[2](theta_start = {hip_start, knee_start}) "Muscle pairs: drives[1] at the hip, drives[2] at the knee";
  Pneumo.Mechanics.Leg leg(hip_start = hip_start, knee_start = knee_start, d_hip = 10, d_knee = 3)
    "Thigh and shank of a 1.8 m, 75 kg wearer, with the rig's joint dampers";
  Real hip_deg(unit = "deg") "Hip flexion in degrees";
  Real knee_deg(unit = "deg") "Knee flexion in degrees";
equation
  connect(drives[1].joint, leg.hip);
  connect(drives[2].joint, leg.knee);
  // Valves closed, then fully open towards the supply
  for i in 1:2 loop
    drives[i].u_flexor = if time < t_open then 5 else 10;
    drives[i].u_extensor = if time < t_open then 5 else 10;
  end for;
  hip_deg = leg.theta_hip*180/Pneumo.Constants.pi;
  knee_deg = leg.theta_knee*180/Pneumo.Constants.pi;
  annotation(experiment(StartTime = 0, StopTime = 10, Interval = 0.01, Tolerance = 1e-6));
end LegRig;
