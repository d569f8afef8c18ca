within Pneumo.Mechanics.Translational;
model Fixed "Flange fixed at a position (the frame)"
  parameter Pneumo.Types.Position s0 = 0 "Position of the flange";
  Pneumo.Interfaces.Flange_b flange "Fixed flange";
equation
  // The frame does not move
  flange.s = s0;
end Fixed;
