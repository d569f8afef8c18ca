// Bad input: unit given as a number.
// run: check
// exit: 1
// stderr: units_string_not_a_string.mo:6:17: error: attribute 'unit' must be a string, e.g. unit = "Pa"
model M
  Real v(unit = 3, start = 0, fixed = true);
equation
  der(v) = 1;
end M;
