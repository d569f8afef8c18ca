within Pneumo.Interfaces;
connector Flange_b "Translational flange (second side of a component): position and cut force, as Modelica.Mechanics.Translational.Interfaces.Flange_b"
  Pneumo.Types.Position s "Absolute position of the flange";
  flow Pneumo.Types.Force f "Cut force acting on the component at this flange, positive in the direction of +s";
end Flange_b;
