// Bad input: a muscle mounted with more pre-stretch than the datasheet allows.
// run: check
// exit: 1
// stderr: $LIB/Pneumo/Actuators/Muscle.mo:62:3: error: assertion failed for the parameters of muscle: Muscle: pretension exceeds data.pretension_max (FESTO: at most 5 %); mount the muscle less stretched
// stderr-has: numerics_muscle_overstretched.mo:7:47: note: 'muscle.pretension' = 0.08
model M
  Pneumo.Actuators.Muscle muscle(pretension = 0.08);
  Pneumo.Mechanics.Translational.Fixed frame(s0 = 0);
  Pneumo.Mechanics.Translational.Fixed end_(s0 = 0.216);
equation
  connect(frame.flange, muscle.flange_a);
  connect(muscle.flange_b, end_.flange);
end M;
