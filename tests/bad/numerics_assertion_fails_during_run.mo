// Bad input: an assertion that fails at t = 0.7, the rows until then are kept.
// run: simulate --stop 1 --interval 0.1 -o out.csv
// exit: 1
// stderr: pneumo: the run stopped at t = 0.6; the rows computed until then are in 'out.csv.part' (incomplete)
// stderr-has: numerics_assertion_fails_during_run.mo:11:3: error: assertion failed at t = 0.7: x must stay below 0.65
// files: out.csv.part !out.csv
model M
  Real x(start = 0, fixed = true);
equation
  der(x) = 1;
  assert(x < 0.65, "x must stay below 0.65");
end M;
