within Pneumo.Actuators.ForceLaws;
partial model PartialForceLaw "Interface of a muscle force law: gauge pressure, contraction and its rate in; force, spring and damping coefficients out"
  parameter Pneumo.Actuators.Data.DMSP20_200N data "Geometry and Tondu-Lopez fit of the muscle (given by the muscle)";
  final parameter Real a_TL(unit = "1") = 3/tan(data.alpha0)^2 "Tondu-Lopez a = 3/tan(alpha0)^2";
  final parameter Real b_TL(unit = "1") = 1/sin(data.alpha0)^2 "Tondu-Lopez b = 1/sin(alpha0)^2";
  input Pneumo.Types.Pressure p_gauge "Gauge pressure, never below 0";
  input Real eps(unit = "1") "Contraction (L0 - L)/L0";
  input Pneumo.Types.Length x "Contraction as a length, eps*L0";
  input Pneumo.Types.Velocity x_dot "Contraction velocity (positive while contracting)";
  output Pneumo.Types.Force F "Force of the law before the muscle clamps it at zero";
  output Real K(unit = "N/m") "Spring coefficient (0 for a static law)";
  output Real B(unit = "N.s/m") "Damping coefficient (0 for a static law)";
end PartialForceLaw;
