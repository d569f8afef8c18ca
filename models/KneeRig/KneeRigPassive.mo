/* The knee rig left to itself: both valves closed (5 V), the shank released from rest at
   45 deg with both muscles at 2.5 bar. The sealed muscles act as gas springs: the leg swings
   about the angle where their torques balance gravity (about 30 deg), the flexor's pressure
   rising as it is stretched and the extensor's falling as it expands, and the swing dies
   away through the joint friction and the cable damping.

   leakage = 0 (the default here) seals the muscles exactly: each muscle's gas mass stays
   constant and, isothermal, p V does too. With the valves' own leakage (0.002 of full
   conductance at the closed centre) the muscles creep towards the pressure at which the
   supply leak balances the exhaust leak, and the equilibrium angle drifts with them.
   thermo selects the muscles' gas model (Isothermal, Adiabatic, Polytropic, HeatTransfer).
   u_valves = 0 vents both muscles instead: they go limp, pulled out by the falling shank
   until their cables slacken, and the shank swings as a pendulum about full extension.
   Stop time 10 s. */
model KneeRigPassive "Knee rig, passive: valves closed, muscles sealed, shank released from 45 deg"
  parameter Real leakage(unit = "1") = 0
    "Conductance of the closed valve paths as a fraction of full (0: sealed muscles; the valve default is 0.002)";
  parameter Pneumo.Types.Angle theta_release = 45*Pneumo.Constants.pi/180 "Angle at which the shank is released";
  parameter Pneumo.Types.Thermo thermo = Pneumo.Types.Thermo.Isothermal "Gas model of both muscles";
  parameter Real u_valves(unit = "V") = 5 "Command of both valves: 5 V closed (sealed muscles), 0 V vented";
  KneeRig rig(theta_start = theta_release, valveF(leakage = leakage), valveE(leakage = leakage),
    flexor(thermo = thermo), extensor(thermo = thermo));
  Pneumo.Types.Mass m_flexor "Gas mass in the flexor";
  Pneumo.Types.Mass m_extensor "Gas mass in the extensor";
  Real theta_deg(unit = "deg") "Knee angle in degrees";
equation
  // Both valves at their closed centre (or venting)
  rig.u_flexor = u_valves;
  rig.u_extensor = u_valves;
  m_flexor = rig.flexor.m;
  m_extensor = rig.extensor.m;
  theta_deg = rig.shank.phi*180/Pneumo.Constants.pi;
  annotation(experiment(StartTime = 0, StopTime = 10, Interval = 0.01, Tolerance = 1e-6));
end KneeRigPassive;
