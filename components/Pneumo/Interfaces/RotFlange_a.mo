within Pneumo.Interfaces;
connector RotFlange_a "Rotational flange (first side of a component): angle, angular velocity and cut torque"
  Pneumo.Types.Angle phi "Absolute rotation angle of the flange";
  Pneumo.Types.AngularVelocity w "Absolute angular velocity of the flange, der(phi), carried so that only components with inertia differentiate";
  flow Pneumo.Types.Torque tau "Cut torque acting on the component at this flange, positive in the direction of +phi";
end RotFlange_a;
