// Bad input: --rtol below zero.
// run: simulate --rtol -1e-6 -o out.csv
// exit: 2
// stderr: pneumo: error: --rtol needs a positive number, got '-1e-6'
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
