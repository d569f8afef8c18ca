// Bad input: as many equations as unknowns, but two determine x and none y.
// run: check
// exit: 1
// stderr: structure_balanced_but_singular.mo:5:7: error: model 'M' is structurally singular: 2 equations for 2 unknowns, but they cannot all be solved; 2 equation(s) compete for 1 variable(s) (remove one of them, or a connect() that duplicates an equation); no equation determines 'y' (add an equation, a binding, or connect the component)
model M
  Real x;
  Real y;
equation
  x = 1;
  2*x = time;
end M;
