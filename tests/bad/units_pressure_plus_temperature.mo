// Bad input: a pressure added to a temperature (--strict-units).
// run: check --strict-units
// exit: 1
// stderr: units_pressure_plus_temperature.mo:9:3: error: unit mismatch in 'T + p' (equation 'der(p) = -(T + p)'): the operands of '+' are K and Pa (kg.m-1.s-2)
model M
  Real p(unit = "Pa", start = 1e5, fixed = true);
  Real T(unit = "K") = 293.15;
equation
  der(p) = -(p + T);
end M;
