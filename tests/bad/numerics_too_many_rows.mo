// Bad input: an output interval so small the file would have more than 1e8 rows.
// run: simulate --interval 1e-12 -o out.csv
// exit: 1
// stderr: pneumo: error: the output interval is so small that the result would have more than 1e8 rows: choose a larger --interval
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
