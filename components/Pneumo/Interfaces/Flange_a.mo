within Pneumo.Interfaces;
connector Flange_a "Translational flange (first side of a component): position, velocity and cut force"
  Pneumo.Types.Position s "Absolute position of the flange";
  Pneumo.Types.Velocity v "Absolute velocity of the flange, der(s), carried so that only components with mass differentiate";
  flow Pneumo.Types.Force f "Cut force acting on the component at this flange, positive in the direction of +s";
end Flange_a;
