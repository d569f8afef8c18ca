// Bad input: a unit that does not exist.
// run: check --strict-units
// exit: 1
// stderr: units_unknown_unit.mo:6:8: error: malformed unit "furlong" of 'd': unknown unit 'furlong'
model M
  Real d(unit = "furlong", start = 0, fixed = true);
equation
  der(d) = 1;
end M;
