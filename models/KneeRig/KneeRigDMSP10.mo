/* The main job's closed loop (KneeRigEPSMC, same gains) with FESTO DMSP-10-200N muscles
   (Pneumo.Actuators.Data.DMSP10_200N) in place of the DMSP-20s, and the allocation's force per
   pressure kF scaled with the muscle's cross-section (a quarter of the DMSP-20's 1.8e-3 N/Pa).
   The DMSP-10 gives at most 630 N (at 8 bar; about 380 N at the rig's 6 bar), about 11 N.m on
   the 30 mm pulley against the shank's 12 N.m of largest gravity torque: it cannot hold the
   upper part of the 10-70 deg sine, and the tracking error shows it. Stop time 20 s. */
model KneeRigDMSP10 = KneeRigEPSMC(
  rig(redeclare model MuscleModel = Pneumo.Actuators.Muscle(data = Pneumo.Actuators.Data.DMSP10_200N())),
  alloc(kF = 4.5e-4))
  "Knee rig under EPSMC with DMSP-10-200N muscles"
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
