// Bad input: --set of a constant.
// run: simulate --set c=2 -o out.csv
// exit: 1
// stderr: semantics_set_a_constant.mo:7:17: error: --set c: 'c' is a constant and cannot be changed
// files: !out.csv !out.csv.part
model M
  constant Real c = 1;
  Real x(start = 1, fixed = true);
equation
  der(x) = -c*x;
end M;
