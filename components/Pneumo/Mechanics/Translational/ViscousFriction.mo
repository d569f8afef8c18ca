within Pneumo.Mechanics.Translational;
model ViscousFriction "Viscous friction against the frame, with an optional smooth Coulomb part"
  parameter Pneumo.Types.TranslationalDampingConstant d = 10 "Viscous friction coefficient";
  parameter Pneumo.Types.Force f_coulomb = 0 "Coulomb (dry) friction force, reached for |v| >> v_smooth";
  parameter Pneumo.Types.Velocity v_smooth(min = 1e-9) = 1e-3 "Velocity scale of the tanh regularisation of the Coulomb part";
  Pneumo.Interfaces.Flange_b flange "Flange that slides against the frame";
  Pneumo.Types.Velocity v "Velocity of the flange, der(flange.s)";
  Pneumo.Types.Force f "Friction force resisting the motion of the flange";
equation
  // Viscous plus regularised Coulomb friction (smooth: no events)
  v = der(flange.s);
  f = d*v + f_coulomb*tanh(v/v_smooth);
  flange.f = f;
end ViscousFriction;
