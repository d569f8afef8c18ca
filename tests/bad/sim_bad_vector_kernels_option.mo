// Bad input: --vector-kernels with an unknown choice.
// run: simulate --vector-kernels fast -o out.csv
// exit: 2
// stderr: pneumo: error: --vector-kernels must be 'pneumo' or 'sundials', got 'fast'
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
