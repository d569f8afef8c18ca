// Bad input: --error-test with an unknown choice.
// run: simulate --error-test some -o out.csv
// exit: 2
// stderr: pneumo: error: --error-test must be 'states' or 'all', got 'some'
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
