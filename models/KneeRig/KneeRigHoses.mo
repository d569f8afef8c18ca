/* KneeRigEPSMC (the main job: the knee rig under the extended proxy-based
   sliding mode controller at 1 kHz, offset sine 10-70 deg at 0.25 Hz) with a
   hose of length L_hose (default 1 m; 4 mm bore, N_hose = 10 segments,
   Pneumo.Lines.Hose, gas-wall heat transfer 24 W/(m2 K)) between each valve's
   port A and its muscle: KneeRigParts.JointDrive's useHoses. The hoses add the
   volume of their bore to each muscle's and delay the valve's pressure by
   L_hose/c (2.9 ms per metre) plus their flow resistance; the pressure sensors
   sit at the muscles, the controller and gains are KneeRigEPSMC's (tuned
   without hoses).

   Run: pneumo simulate models/KneeRig/KneeRigHoses.mo --set L_hose=2 -o out.csv
   Stop time 20 s. */
model KneeRigHoses "Knee rig, EPSMC at 1 kHz, with a hose of length L_hose between each valve and its muscle"
  extends KneeRigEPSMC(rig(useHoses = true, L_hose = L_hose, N_hose = N_hose));
  parameter Pneumo.Types.Length L_hose = 1 "Length of each hose between valve and muscle";
  parameter Integer N_hose = 10 "Segments per hose (structural: set it in a variant, not with --set)";
  annotation(experiment(StartTime = 0, StopTime = 20, Interval = 0.01, Tolerance = 1e-5));
end KneeRigHoses;
