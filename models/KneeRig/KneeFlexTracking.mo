// pneumo-test: invalid model until pneumo optimize has written ../../flex.csv (tests/optim_rig runs it on a real table)
/* The minimum-air flexion (KneeFlexMinAir) on the library rig, closed loop: the optimised valve
   commands uF, uE as feedforward, the optimised angle theta as the reference of a PID
   (Pneumo.Control.PID) whose output opens one valve and closes the other around them.

     pneumo optimize models/KneeRig/KneeFlexMinAir.mo -o flex.csv
     pneumo simulate models/KneeRig/KneeFlexTracking.mo -o tracking.csv
     pneumo simulate models/KneeRig/KneeFlexTracking.mo --set k_valve=0 -o feedforward.csv

   The commands were designed on KneeFlexPlant, the smooth stand-in of the rig; KneeRig is the
   rig itself, with the valve spools' dynamics, cables that go slack and stretch, 50 g end
   fittings, muscle end stops and the full ISO 6358 valve paths. Here it is seated like the
   problem (the shank hangs at theta = pi/2, the leg starts held out horizontally at theta = 0)
   and starts in the same static balance: the flexor at p_bias gauge, the extensor at the
   pressure whose Tondu-Lopez force holds the leg. k_valve = 0 leaves the feedforward alone.
   error_deg is the measured minus the optimised angle: on the 50-interval optimum the
   feedforward alone stays within 0.71 deg (0.40 deg RMS) of it, with the PID within 0.20 deg
   (0.09 deg RMS).

   The feedback acts on the extensor valve in the obvious sense, but on the flexor it helps
   only above the closed centre: below 5 V a flexor under ambient pressure (it is, during the
   fall) takes air in through the exhaust path, and raising its command narrows that path.

   inputFile is relative to this file: the default, ../../flex.csv, is the table the first
   command writes in the repository root (run both from there). */
model KneeFlexTracking "Library knee rig, seated, following the minimum-air flexion: optimised commands as feedforward plus a PID on the angle"
  parameter String inputFile = "../../flex.csv" "Trajectory table of pneumo optimize (time,uF,uE,theta,omega,...)";
  parameter Integer columnF = 2 "Column of uF";
  parameter Integer columnE = 3 "Column of uE";
  parameter Integer columnTheta = 4 "Column of the optimised theta";
  parameter Integer columnOmega = 5 "Column of the optimised omega";
  parameter Real k_valve(unit = "V/(N.m)") = 1 "Valve voltage per N.m of the PID's output (0: feedforward alone)";
  parameter Pneumo.Types.Pressure p_bias = 0.2e5 "Flexor gauge pressure at the start (as KneeFlexPlant)";
  final parameter Real deg = Pneumo.Constants.pi/180 "One degree in radians";
  // Static balance at theta = 0, seated: r (T_E - T_F) = m g l, T = pi r0^2 p_gauge k(eps)
  final parameter Real A_TL(unit = "m2") = Pneumo.Constants.pi*rig.flexor.data.r0^2 "Tondu-Lopez area pi r0^2";
  final parameter Real kF0(unit = "1") = rig.flexor.a_TL*(1 - rig.flexor.data.k_TL*rig.eps_flexor0)^2 - rig.flexor.b_TL
    "Tondu-Lopez factor of the flexor at theta = 0";
  final parameter Real kE0(unit = "1") = rig.extensor.a_TL*(1 - rig.extensor.data.k_TL*rig.eps_extensor0)^2 - rig.extensor.b_TL
    "Tondu-Lopez factor of the extensor at theta = 0";
  final parameter Pneumo.Types.Pressure gE0 = (A_TL*p_bias*kF0 + rig.shank.mgl/rig.r)/(A_TL*kE0) "Extensor gauge pressure at the start";
  KneeRig rig(theta_start = 0, shank(theta_down = Pneumo.Constants.pi/2),
    flexor(p_start = rig.flexor.p_ambient + p_bias), extensor(p_start = rig.extensor.p_ambient + gE0)) "The library rig, seated";
  Pneumo.Blocks.CsvTable commandF(fileName = inputFile, column = columnF) "Feedforward flexor valve command (V)";
  Pneumo.Blocks.CsvTable commandE(fileName = inputFile, column = columnE) "Feedforward extensor valve command (V)";
  Pneumo.Blocks.CsvTable thetaOptimised(fileName = inputFile, column = columnTheta) "Optimised knee angle (rad)";
  Pneumo.Blocks.CsvTable omegaOptimised(fileName = inputFile, column = columnOmega) "Optimised knee angular velocity (rad/s)";
  // Derivative-heavy: the valve-to-angle path is a chain of three integrators (pressure, velocity,
  // angle), so a proportional gain alone, or a large integral one, makes the tracking worse
  Pneumo.Control.PID ctrl(kp = 10, ki = 2, kd = 8, Tf = 0.01, u_max = 5) "Angle feedback (output in N.m, k_valve V per N.m)";
  Real theta_deg(unit = "deg") "Measured knee angle";
  Real theta_opt_deg(unit = "deg") "Optimised knee angle";
  Real error_deg(unit = "deg") "Measured minus optimised knee angle";
equation
  ctrl.r = thetaOptimised.y;
  ctrl.dr = omegaOptimised.y;
  ctrl.ddr = 0;
  ctrl.y = rig.theta_meas;
  ctrl.dy = rig.shank.w;
  // Feedforward plus feedback: the PID opens the flexor valve and closes the extensor's together
  rig.u_flexor = noEvent(min(max(commandF.y + k_valve*ctrl.u, 0), 10));
  rig.u_extensor = noEvent(min(max(commandE.y - k_valve*ctrl.u, 0), 10));
  theta_deg = rig.theta_meas/deg;
  theta_opt_deg = thetaOptimised.y/deg;
  error_deg = theta_deg - theta_opt_deg;
  annotation(experiment(StartTime = 0, StopTime = 1, Interval = 0.005, Tolerance = 1e-6));
end KneeFlexTracking;
