// Bad input: a switch without hysteresis that chatters.
// run: simulate -o out.csv
// exit: 1
// stderr: pneumo: the run stopped at t = 0.1; the rows computed until then are in 'out.csv.part' (incomplete)
// stderr-has: pneumo: error: chattering (a sliding mode) at t = 0.1: the relation 'x > 0' switches back at once: x = 0, and on either side the model drives it back to zero (rate -1 after the last switch), so the solution would slide along x = 0, which pneumo does not integrate; add hysteresis or a boundary layer (a continuous switch near the surface), or use noEvent() around a relation whose two branches join continuously
// files: out.csv.part !out.csv
model M
  Real x(start = 0.1, fixed = true);
equation
  der(x) = if x > 0 then -1 else 1;
end M;
