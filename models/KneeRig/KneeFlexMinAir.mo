/* Minimum-air knee flexion: from the leg held horizontal at rest (theta = 0, seated, see
   KneeFlexPlant) to 90 deg with zero velocity, in 1 s, drawing the least air from the supply.

   Limits: valve commands 0-10 V (the inputs' min/max), muscle pressures up to the rated 6 bar
   gauge, contractions within the 25 % stroke, no overshoot beyond 95 deg. The objective is the
   air drawn in grams plus a small valve-effort term (1e-4 g per V^2 s, a tenth of the optimum)
   that makes the optimum unique where the air does not depend on a command (the extensor's
   venting). The optimum vents the extensor, lets gravity flex the knee and brakes it with the
   extensor's own compressed air; the flexor draws air from the exhaust side (below 5 V), so the
   supply gives little more than the valves' leakage.

   The starting trajectory is a simulation with the commands at their start values: 1.5 V on the
   extensor brings the knee to about 87 deg at 1 s (with 5 V, the closed valve, it does not move).

     pneumo optimize models/KneeRig/KneeFlexMinAir.mo -o flex.csv
     pneumo simulate models/KneeRig/KneeFlexReplay.mo -o replay.csv */
optimization KneeFlexMinAir(objective = cost(finalTime), startTime = 0, finalTime = 1.0)
  extends KneeFlexPlant(uE(start = 1.5));
  parameter Real w_effort(unit = "g/(V2.s)") = 1e-4 "Weight of the valve effort";
  parameter Pneumo.Types.Angle theta_final = 90*Pneumo.Constants.pi/180 "Flexion to reach";
  parameter Pneumo.Types.Angle theta_max = 95*Pneumo.Constants.pi/180
    "Largest angle on the way: a 5 deg overshoot, below the extensor's braid lock (97.6 deg, where its volume vanishes)";
  Real cost(start = 0, fixed = true, nominal = 0.01) "Air drawn from the supply (g) plus the valve effort";
equation
  der(cost) = -1e3*supply.port.m_flow + w_effort*((uF - 5)^2 + (uE - 5)^2);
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
  // The mesh pneumo optimize uses unless --scheme, --order or --intervals say otherwise
  annotation(__pneumo(scheme = "radau", order = 3, intervals = 50));
end KneeFlexMinAir;
