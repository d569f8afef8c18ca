within Pneumo.Interfaces;
connector RotFlange_a "Rotational flange (first side of a component): angle and cut torque, as Modelica.Mechanics.Rotational.Interfaces.Flange_a"
  Pneumo.Types.Angle phi "Absolute rotation angle of the flange";
  flow Pneumo.Types.Torque tau "Cut torque acting on the component at this flange, positive in the direction of +phi";
end RotFlange_a;
