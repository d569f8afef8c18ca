// Bad input: two fixed-pressure sources connected to each other.
// run: check
// exit: 1
// stderr: structure_two_pressure_sources_joined.mo:5:7: error: model 'M' is structurally singular: 8 equations for 8 unknowns, but they cannot all be solved; 3 equation(s) compete for 2 variable(s) (remove one of them, or a connect() that duplicates an equation); no equation determines 4 variables (add an equation, a binding, or connect the component)
model M
  Pneumo.Sources.FixedPressure a(p = 2e5);
  Pneumo.Sources.FixedPressure b(p = 3e5);
equation
  connect(a.port, b.port);
end M;
