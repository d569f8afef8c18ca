// Bad input: --model names a class the file does not have.
// run: check --model Nope
// exit: 1
// stderr: pneumo: error: --model Nope: no such class (classes in semantics_model_option_unknown.mo: M)
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
