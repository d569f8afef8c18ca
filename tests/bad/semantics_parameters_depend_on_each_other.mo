// Bad input: two parameters whose values depend on each other.
// run: check
// exit: 1
// stderr: semantics_parameters_depend_on_each_other.mo:6:18: error: the value of parameter 'a' depends on itself
model M
  parameter Real a = 2*b;
  parameter Real b = a/2;
  Real x(start = 1, fixed = true);
equation
  der(x) = -a*x;
end M;
