// Bad input: a fixed step on which the sample instants do not fall.
// run: simulate --solver sdirk2 --step 3e-3 --stop 0.1 -o out.csv
// exit: 1
// stderr: sim_bad_step_sample.mo:11:8: error: --step 0.003: the sample() at 0 every 0.01 s does not fall on the steps; choose a step that divides it
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
  discrete Real u(start = 0);
equation
  der(x) = u - x;
  when sample(0, 0.01) then
    u = 1 - x;
  end when;
end M;
