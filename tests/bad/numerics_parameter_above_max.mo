// Bad input: a parameter above its declared maximum.
// run: check
// exit: 1
// stderr: numerics_parameter_above_max.mo:6:40: error: parameter 'k' = 2 is above its maximum 1: give it a value of at most 1
model M
  parameter Real k(min = 0, max = 1) = 2;
  Real x(start = 1, fixed = true);
equation
  der(x) = -k*x;
end M;
