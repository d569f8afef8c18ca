// Bad input: a Boolean added to a number.
// run: check
// exit: 1
// stderr: semantics_boolean_in_arithmetic.mo:8:12: error: type mismatch: arithmetic needs a Real or Integer operand, found Boolean
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = true + x;
end M;
