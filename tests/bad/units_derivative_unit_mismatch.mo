// Bad input: der(p) in Pa/s set equal to a temperature.
// run: check --strict-units
// exit: 1
// stderr: units_derivative_unit_mismatch.mo:9:3: error: unit mismatch in equation 'der(p) = T': left side is Pa.s-1 (kg.m-1.s-3), right side is K
model M
  Real p(unit = "Pa", start = 1e5, fixed = true);
  parameter Real T(unit = "K") = 293.15;
equation
  der(p) = T;
end M;
