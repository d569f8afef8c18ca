/* Minimum-time knee flexion: from the leg held horizontal at rest (theta = 0, seated, see
   KneeFlexPlant) to 90 deg with zero velocity, as fast as the valves and muscles allow; the
   final time is free between 0.25 s and 1.5 s. Limits as in KneeFlexMinAir. A valve-effort
   term (1e-2 s per V^2 s, a quarter of the objective at the optimum) keeps the commands off
   the bounds where the time hardly depends on them. The effort state's nominal, 0.1, is its
   size at the optimum (0.137 s): with 0.01 the scaling made Ipopt take 213 iterations instead
   of 117 on 20 intervals, and 333 instead of 164 on 50 (from the simulated start).

   The optimum is nearly bang-bang: the extensor valve vents at once, the flexor valve opens
   fully to pull, and the extensor closes at the end, braking the knee with the air the stretch
   compresses. The starting trajectory is a simulation of 0.4 s with the commands at their start
   values, the flexor valve fully open and the extensor's fully vented: the knee reaches 87 deg
   and nearly stops there by itself.

     pneumo optimize models/KneeRig/KneeFlexMinTime.mo -o flex_fast.csv */
optimization KneeFlexMinTime(objective = finalTime + effort(finalTime), startTime = 0,
    finalTime(free = true, min = 0.25, max = 1.5, initialGuess = 0.4))
  extends KneeFlexPlant(uF(start = 10), uE(start = 0));
  parameter Real w_effort(unit = "1/V2") = 1e-2 "Weight of the valve effort";
  parameter Pneumo.Types.Angle theta_final = 90*Pneumo.Constants.pi/180 "Flexion to reach";
  parameter Pneumo.Types.Angle theta_max = 95*Pneumo.Constants.pi/180
    "Largest angle on the way: a 5 deg overshoot, below the extensor's braid lock (97.6 deg, where its volume vanishes)";
  Real effort(start = 0, fixed = true, nominal = 0.1) "Valve effort, weighted (s)";
equation
  der(effort) = w_effort*((uF - 5)^2 + (uE - 5)^2);
constraint
  // Flexed and at rest at the end
  theta(finalTime) = theta_final;
  omega(finalTime) = 0;
  // No overshoot beyond theta_max, the muscles' stroke and rated pressure
  theta <= theta_max;
  flexor.eps <= flexor.data.eps_max;
  extensor.eps <= extensor.data.eps_max;
  flexor.p <= p_ambient + flexor.data.p_gauge_max;
  extensor.p <= p_ambient + extensor.data.p_gauge_max;
end KneeFlexMinTime;
