/* Feedforward valve commands for one gait cycle: the knee angle of the standing rig
   (theta_down = 0, gravity extends the knee) follows the gait curve of knee_gait.csv
   (examples/paper/gait/README.md; 3.8-62 deg) over a 2 s cycle (the rig's period in
   KneeRigLoop) in least squares, from rest at the curve's first angle (5 deg). The integrand
   is the tracking error in rad^2 plus a small valve-effort term (1e-5 rad^2 per V^2).
   Limits as in KneeFlexMinAir, with the device's 90 deg as the upper bound on theta. Replay
   with KneeFlexReplay(inputFile = "gait_ff.csv", theta_down = 0, theta_start = 5 deg) over 2 s.

     pneumo optimize models/KneeRig/KneeGaitFeedforward.mo -o gait_ff.csv */
optimization KneeGaitFeedforward(objectiveIntegrand = (theta - theta_ref)^2 + w_effort*((uF - 5)^2 + (uE - 5)^2),
    startTime = 0, finalTime = gait_period)
  extends KneeFlexPlant(theta_down = 0, theta_start = 5*Pneumo.Constants.pi/180);
  parameter Pneumo.Types.Time gait_period = 2 "Duration of the gait cycle on the rig";
  parameter Real w_effort(unit = "1/V2") = 1e-5 "Weight of the valve effort";
  parameter String gaitFile = "knee_gait.csv" "Gait curve: cycle fraction, angle in deg";
  Pneumo.Types.Angle theta_ref "Gait reference angle";
equation
  theta_ref = Pneumo.Functions.interpolateCsv(gaitFile, 2, time/gait_period)*Pneumo.Constants.pi/180;
constraint
  theta <= 90*Pneumo.Constants.pi/180;
  flexor.eps <= flexor.data.eps_max;
  extensor.eps <= extensor.data.eps_max;
  flexor.p <= p_ambient + flexor.data.p_gauge_max;
  extensor.p <= p_ambient + extensor.data.p_gauge_max;
end KneeGaitFeedforward;
