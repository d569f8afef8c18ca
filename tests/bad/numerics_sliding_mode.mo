// Bad input: a switch that reaches its surface at t = 3/4, where both sides drive it back: a
// sliding mode, reported where it starts whatever the output interval.
// run: simulate --interval 0.01 -o out.csv
// exit: 1
// stderr: pneumo: the run stopped at t = 0.75; the rows computed until then are in 'out.csv.part' (incomplete)
// stderr-has: pneumo: error: chattering (a sliding mode) at t = 0.75: the relation 'x >= 2' switches back at once
// files: out.csv.part !out.csv
model M
  Real x(start = 5, fixed = true);
equation
  der(x) = if x >= 2 then -4 else 1;
end M;
