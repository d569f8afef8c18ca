// Bad input: a sample interval far below the time resolution of events (it would take ~1e300
// ticks to reach the stop time).
// run: simulate --set Ts=1e-300 -o out.csv
// exit: 1
// stderr: numerics_sample_interval_below_resolution.mo:11:8: error: sample() interval 1e-300 s is below what the time resolution of events (1e-12 s up to t = 1) can separate: its instants would merge; give it an interval of at least 1e-11 s
// files: !out.csv !out.csv.part
model M
  parameter Real Ts = 0.1;
  Integer n(start = 0);
equation
  when sample(0, Ts) then
    n = pre(n) + 1;
  end when;
  annotation(experiment(StopTime = 1));
end M;
