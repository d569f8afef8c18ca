// Bad input: sqrt() of a Boolean.
// run: check
// exit: 1
// stderr: semantics_sqrt_of_boolean.mo:8:20: error: type mismatch: sqrt() needs a Real or Integer operand, found Boolean
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -sqrt(x > 0);
end M;
