// Bad input: a unit string that is not a unit.
// run: check --strict-units
// exit: 1
// stderr: units_malformed_unit_string.mo:6:8: error: malformed unit "m//s" of 'v': unexpected '/' at character 3
model M
  Real v(unit = "m//s", start = 0, fixed = true);
equation
  der(v) = 1;
end M;
