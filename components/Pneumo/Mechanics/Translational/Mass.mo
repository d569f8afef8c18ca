within Pneumo.Mechanics.Translational;
model Mass "Sliding point mass (both flanges at its position)"
  parameter Pneumo.Types.Mass m = 1 "Mass";
  parameter Pneumo.Types.Position s_start = 0 "Initial position";
  parameter Pneumo.Types.Velocity v_start = 0 "Initial velocity";
  Pneumo.Interfaces.Flange_a flange_a "First flange";
  Pneumo.Interfaces.Flange_b flange_b "Second flange";
  Pneumo.Types.Position s(start = s_start, fixed = true) "Position (state)";
  Pneumo.Types.Velocity v(start = v_start, fixed = true) "Velocity (state)";
  Pneumo.Types.Acceleration a "Acceleration";
equation
  // Both flanges move with the mass
  flange_a.s = s;
  flange_b.s = s;
  // Newton's second law
  v = der(s);
  a = der(v);
  m*a = flange_a.f + flange_b.f;
end Mass;
