/* The main job's closed loop (KneeRigEPSMC, same gains) with FESTO DMSP-40-200N muscles
   (Pneumo.Actuators.Data.DMSP40_200N) in place of the DMSP-20s, and the allocation's force per
   pressure kF scaled with the muscle's cross-section (four times the DMSP-20's 1.8e-3 N/Pa), so
   that a torque command asks for a quarter of the pressure difference. Stop time 20 s. */
model KneeRigDMSP40 = KneeRigEPSMC(
  rig(redeclare model MuscleModel = Pneumo.Actuators.Muscle(data = Pneumo.Actuators.Data.DMSP40_200N())),
  alloc(kF = 7.2e-3))
  "Knee rig under EPSMC with DMSP-40-200N muscles"
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
