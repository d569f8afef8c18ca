// Bad input: a switch without hysteresis that chatters.
// run: simulate -o out.csv
// exit: 1
// stderr: pneumo: the run stopped at t = 0.104; the rows computed until then are in 'out.csv.part' (incomplete)
// stderr-has: pneumo: error: chattering at t = 0.104: 200 state events within 2.29219e-13 s, last triggered by x > 0; likely cause: the model switches back and forth (add hysteresis, or use noEvent() around a relation whose two branches join continuously)
// files: out.csv.part !out.csv
model M
  Real x(start = 0.1, fixed = true);
equation
  der(x) = if x > 0 then -1 else 1;
end M;
