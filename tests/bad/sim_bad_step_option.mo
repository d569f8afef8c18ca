// Bad input: --step that is not positive.
// run: simulate --solver sdirk2 --step -1e-3 -o out.csv
// exit: 2
// stderr: pneumo: error: --step needs a positive number, got '-1e-3'
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
