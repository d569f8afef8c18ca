// Bad input: a muscle without end stop that contracts beyond its stroke.
// run: simulate --stop 1 -o out.csv
// exit: 1
// stderr: pneumo: the run stopped at t = 0.01; the rows computed until then are in 'out.csv.part' (incomplete)
// stderr-has: $LIB/Pneumo/Actuators/Muscle.mo:63:3: error: assertion failed at t = 0.0103623 in muscle: Muscle: contracted beyond its stroke data.eps_max with useEndStop = false; set useEndStop = true or limit the travel
// files: out.csv.part !out.csv
model M
  Pneumo.Actuators.Muscle muscle(p_start = 7e5, useEndStop = false);
  Pneumo.Mechanics.Translational.Fixed frame(s0 = 0);
  Pneumo.Mechanics.Translational.Mass load(m = 1, s_start = 0);
equation
  connect(frame.flange, muscle.flange_a);
  connect(muscle.flange_b, load.flange_a);
end M;
