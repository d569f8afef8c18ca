// Bad input: --interval 0.
// run: simulate --interval 0 -o out.csv
// exit: 1
// stderr: pneumo: error: the output interval must be positive: give --interval (or the experiment Interval) a positive number of seconds
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
