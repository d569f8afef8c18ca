// Bad input: sample() with a negative interval.
// run: simulate -o out.csv
// exit: 1
// stderr: numerics_sample_negative_interval.mo:9:8: error: sample() needs a positive interval, got -0.1
// files: !out.csv !out.csv.part
model M
  discrete Real y(start = 0);
equation
  when sample(0, -0.1) then
    y = pre(y) + 1;
  end when;
end M;
