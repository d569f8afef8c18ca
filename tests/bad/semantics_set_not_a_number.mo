// Bad input: --set with a value that is not a number.
// run: simulate --set k=fast -o out.csv
// exit: 2
// stderr: pneumo: error: --set k needs a number, got 'fast'
// files: !out.csv !out.csv.part
model M
  parameter Real k = 1;
  Real x(start = 1, fixed = true);
equation
  der(x) = -k*x;
end M;
