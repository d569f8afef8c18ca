// Bad input: extends a class that does not exist.
// run: check
// exit: 1
// stderr: semantics_extends_unknown_class.mo:6:11: error: unknown class 'Pneumo.Chambers.Volum'
model M
  extends Pneumo.Chambers.Volum;
end M;
