// Bad input: a parameter with fixed = false and no initial equation to find it.
// run: check
// exit: 1
// stderr: init_free_parameter_without_equation.mo:5:7: error: the initialisation of model 'M' is under-determined: 2 equations for 3 unknowns; 1 more equation is needed to determine der(x), k; add an initial equation, give a start value with fixed = true, or make a parameter fixed = true
model M
  parameter Real k(fixed = false, start = 1);
  Real x(start = 1, fixed = true);
equation
  der(x) = -k*x;
end M;
