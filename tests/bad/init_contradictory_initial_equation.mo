// Bad input: fixed = true and an initial equation for the same state.
// run: check
// exit: 1
// stderr: init_contradictory_initial_equation.mo:5:7: error: the initialisation of model 'M' is over-determined: 2 equations compete for 1 unknown (x); remove an initial equation, or set fixed = false on a start value that another equation already determines
model M
  Real x(start = 1, fixed = true);
initial equation
  x = 2;
equation
  der(x) = -x;
end M;
