within Pneumo.Mechanics.Rotational;
model Fixed "Flange fixed at an angle (the frame)"
  parameter Pneumo.Types.Angle phi0 = 0 "Angle of the flange";
  Pneumo.Interfaces.RotFlange_b flange "Fixed flange";
equation
  // The frame does not turn
  flange.phi = phi0;
end Fixed;
