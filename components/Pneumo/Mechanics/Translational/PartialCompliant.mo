within Pneumo.Mechanics.Translational;
partial model PartialCompliant "Massless element between two flanges, with relative position, velocity and the force it transmits"
  Pneumo.Interfaces.Flange_a flange_a "First flange";
  Pneumo.Interfaces.Flange_b flange_b "Second flange";
  Pneumo.Types.Position s_rel "Relative position flange_b.s - flange_a.s";
  Pneumo.Types.Velocity v_rel "Relative velocity der(s_rel)";
  Pneumo.Types.Force f "Force transmitted from flange_a to flange_b (positive pulls the flanges together)";
equation
  // Relative motion of the flanges
  s_rel = flange_b.s - flange_a.s;
  v_rel = der(s_rel);
  // No mass: equal and opposite cut forces
  flange_b.f = f;
  flange_a.f = -f;
end PartialCompliant;
