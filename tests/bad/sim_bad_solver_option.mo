// Bad input: --solver with an unknown scheme.
// run: simulate --solver rk4 -o out.csv
// exit: 2
// stderr: pneumo: error: --solver must be ida, sdirk2, sdirk3, bdf2 or euler, got 'rk4'
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
