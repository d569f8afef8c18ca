// Bad input: --interval 0.
// run: simulate --interval 0 -o out.csv
// exit: 2
// stderr: pneumo: error: --interval needs a positive number, got '0'
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
