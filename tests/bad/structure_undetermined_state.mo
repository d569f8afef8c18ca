// Bad input: a state with no equation: der(y) never appears.
// run: check
// exit: 1
// stderr: structure_undetermined_state.mo:5:7: error: model 'M' is under-determined: 1 equation for 2 unknowns; no equation determines 2 variables (add an equation, a binding, or connect the component)
model M
  Real x(start = 1, fixed = true);
  Real y(start = 0, fixed = true);
equation
  der(x) = -x + y;
end M;
