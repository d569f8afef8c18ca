// Bad input: --rtol below zero.
// run: simulate --rtol -1e-6 -o out.csv
// exit: 1
// stderr: pneumo: error: tolerances must be positive: give --rtol and --atol (or the experiment Tolerance) a positive value, e.g. 1e-6
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
