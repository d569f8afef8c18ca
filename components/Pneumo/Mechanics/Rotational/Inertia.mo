within Pneumo.Mechanics.Rotational;
model Inertia "Rigid body turning about a fixed axis (both flanges at its angle)"
  parameter Pneumo.Types.Inertia J = 1e-3 "Moment of inertia about the axis";
  parameter Pneumo.Types.Angle phi_start = 0 "Initial angle";
  parameter Pneumo.Types.AngularVelocity w_start = 0 "Initial angular velocity";
  Pneumo.Interfaces.RotFlange_a flange_a "First flange";
  Pneumo.Interfaces.RotFlange_b flange_b "Second flange";
  Pneumo.Types.Angle phi(start = phi_start, fixed = true) "Angle (state)";
  Pneumo.Types.AngularVelocity w(start = w_start, fixed = true) "Angular velocity (state)";
  Pneumo.Types.AngularAcceleration a "Angular acceleration";
equation
  // Both flanges turn with the body
  flange_a.phi = phi;
  flange_b.phi = phi;
  // Euler's law for a fixed axis
  w = der(phi);
  a = der(w);
  J*a = flange_a.tau + flange_b.tau;
end Inertia;
