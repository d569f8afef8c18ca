// Bad input: a parameter whose value is NaN.
// run: check
// exit: 1
// stderr: numerics_parameter_nan.mo:6:22: error: parameter 'k' evaluates to NaN: check its expression for a division by zero, or sqrt or log of a negative number
model M
  parameter Real k = sqrt(-1);
  Real x(start = 1, fixed = true);
equation
  der(x) = -k*x;
end M;
