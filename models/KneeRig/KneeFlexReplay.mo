// pneumo-test: invalid model until pneumo optimize has written ../../flex.csv (tests/optim_rig replays a real table)
/* Replay, open loop, of valve commands designed by pneumo optimize: KneeFlexPlant driven by the
   columns uF and uE of the optimiser's trajectory table (linear interpolation in time, the
   last row held), next to the optimised angle from the same table.

     pneumo optimize models/KneeRig/KneeFlexMinAir.mo -o flex.csv
     pneumo simulate models/KneeRig/KneeFlexReplay.mo -o replay.csv

   inputFile is relative to this file: the default, ../../flex.csv, is the flex.csv written in
   the repository root by the command above (run both from there). For another table write a
   one-line model, e.g. model MyReplay extends KneeFlexReplay(inputFile = "/abs/path.csv"); end
   MyReplay; (and theta_down, theta_start to match a problem other than the flexion). The table
   has the header time,uF,uE,theta,... (the plant declares these first, so they are columns 2-4
   of any trajectory of an optimization that extends KneeFlexPlant).
   deviation_deg is the replayed minus the optimised knee angle. */
model KneeFlexReplay "Knee rig replaying optimised valve commands open loop, with the deviation from the optimised angle"
  parameter String inputFile = "../../flex.csv" "Trajectory table of pneumo optimize (time,uF,uE,theta,...)";
  parameter Integer columnF = 2 "Column of uF";
  parameter Integer columnE = 3 "Column of uE";
  parameter Integer columnTheta = 4 "Column of the optimised theta";
  parameter Pneumo.Types.Angle theta_down = Pneumo.Constants.pi/2 "Orientation of the plant (as the problem)";
  parameter Pneumo.Types.Angle theta_start = 0 "Initial knee angle (as the problem)";
  Pneumo.Blocks.CsvTable commandF(fileName = inputFile, column = columnF) "Flexor valve command (V)";
  Pneumo.Blocks.CsvTable commandE(fileName = inputFile, column = columnE) "Extensor valve command (V)";
  Pneumo.Blocks.CsvTable thetaOptimised(fileName = inputFile, column = columnTheta) "Optimised knee angle (rad)";
  KneeFlexPlant plant(theta_down = theta_down, theta_start = theta_start) "The plant the commands were designed on";
  Real theta_deg(unit = "deg") "Replayed knee angle";
  Real theta_opt_deg(unit = "deg") "Optimised knee angle";
  Real deviation_deg(unit = "deg") "Replayed minus optimised knee angle";
equation
  plant.uF = commandF.y;
  plant.uE = commandE.y;
  theta_deg = plant.theta*180/Pneumo.Constants.pi;
  theta_opt_deg = thetaOptimised.y*180/Pneumo.Constants.pi;
  deviation_deg = theta_deg - theta_opt_deg;
  annotation(experiment(StartTime = 0, StopTime = 1, Interval = 0.005, Tolerance = 1e-8));
end KneeFlexReplay;
