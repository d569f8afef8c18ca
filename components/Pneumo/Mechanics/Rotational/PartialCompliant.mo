within Pneumo.Mechanics.Rotational;
partial model PartialCompliant "Element without inertia between two rotational flanges, with relative angle, angular velocity and the torque it transmits"
  Pneumo.Interfaces.RotFlange_a flange_a "First flange";
  Pneumo.Interfaces.RotFlange_b flange_b "Second flange";
  Pneumo.Types.Angle phi_rel "Relative angle flange_b.phi - flange_a.phi";
  Pneumo.Types.AngularVelocity w_rel "Relative angular velocity der(phi_rel)";
  Pneumo.Types.Torque tau "Torque transmitted from flange_a to flange_b (positive turns flange_b back towards flange_a)";
equation
  // Relative motion of the flanges
  phi_rel = flange_b.phi - flange_a.phi;
  w_rel = der(phi_rel);
  // No inertia: equal and opposite cut torques
  flange_b.tau = tau;
  flange_a.tau = -tau;
end PartialCompliant;
