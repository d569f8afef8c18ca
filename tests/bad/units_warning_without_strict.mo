// Bad input: the same mismatch is only a warning without --strict-units.
// run: check
// exit: 0
// stderr: units_warning_without_strict.mo:9:3: warning: unit mismatch in 'T + p' (equation 'der(p) = -(T + p)'): the operands of '+' are K and Pa (kg.m-1.s-2)
model M
  Real p(unit = "Pa", start = 1e5, fixed = true);
  Real T(unit = "K") = 293.15;
equation
  der(p) = -(p + T);
end M;
