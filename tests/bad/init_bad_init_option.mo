// Bad input: --init with an unknown mode.
// run: simulate --init warm -o out.csv
// exit: 2
// stderr: pneumo: error: --init must be 'start' or 'steady', got 'warm'
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
