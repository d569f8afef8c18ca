// Bad input: an initial equation without a real solution.
// run: simulate -o out.csv
// exit: 1
// stderr: init_no_real_solution.mo:6:7: error: the initialisation of model 'M' failed at t = 0: Newton's method did not converge on the equation solving x, with the values of the blocks before it (the Jacobian is singular: 'x' is not determined at this point)
// files: !out.csv !out.csv.part
model M
  Real x(start = 1);
initial equation
  x^2 = -1;
equation
  der(x) = -x;
end M;
