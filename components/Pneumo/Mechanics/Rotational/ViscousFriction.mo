within Pneumo.Mechanics.Rotational;
model ViscousFriction "Viscous bearing friction against the frame, with an optional smooth Coulomb part"
  parameter Pneumo.Types.RotationalDampingConstant d = 0.1 "Viscous friction coefficient";
  parameter Pneumo.Types.Torque tau_coulomb = 0 "Coulomb (dry) friction torque, reached for |w| >> w_smooth";
  parameter Pneumo.Types.AngularVelocity w_smooth(min = 1e-9) = 1e-2 "Angular velocity scale of the tanh regularisation of the Coulomb part";
  Pneumo.Interfaces.RotFlange_b flange "Flange that turns against the frame";
  Pneumo.Types.AngularVelocity w "Angular velocity of the flange, der(flange.phi)";
  Pneumo.Types.Torque tau "Friction torque resisting the motion of the flange";
equation
  // Viscous plus regularised Coulomb friction (smooth: no events)
  w = der(flange.phi);
  tau = d*w + tau_coulomb*tanh(w/w_smooth);
  flange.tau = tau;
end ViscousFriction;
