// Bad input: a modifier of a final parameter.
// run: check
// exit: 1
// stderr: semantics_modify_final_parameter.mo:6:34: error: 'a_TL' is declared final and cannot be modified
model M
  Pneumo.Actuators.Muscle muscle(a_TL = 10);
end M;
