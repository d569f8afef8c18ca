// Bad input: --restart with an unknown choice.
// run: simulate --restart often -o out.csv
// exit: 2
// stderr: pneumo: error: --restart must be 'learned' or 'ida', got 'often'
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
