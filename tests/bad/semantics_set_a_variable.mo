// Bad input: --set of a variable, not a parameter.
// run: simulate --set x=2 -o out.csv
// exit: 1
// stderr: semantics_set_a_variable.mo:7:8: error: --set x: 'x' is a variable, not a parameter; set the parameter that gives its start value instead
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
