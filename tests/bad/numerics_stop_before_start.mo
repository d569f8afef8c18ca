// Bad input: --stop before --start.
// run: simulate --start 2 --stop 1 -o out.csv
// exit: 1
// stderr: pneumo: error: the stop time (1) must be after the start time (2): set --stop or the experiment StopTime
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
