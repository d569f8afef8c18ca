within Pneumo.Interfaces;
connector RotFlange_b "Rotational flange (second side of a component): angle and cut torque, as Modelica.Mechanics.Rotational.Interfaces.Flange_b"
  Pneumo.Types.Angle phi "Absolute rotation angle of the flange";
  flow Pneumo.Types.Torque tau "Cut torque acting on the component at this flange, positive in the direction of +phi";
end RotFlange_b;
