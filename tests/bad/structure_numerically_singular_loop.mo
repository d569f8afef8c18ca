// Bad input: an algebraic loop whose equations are linearly dependent.
// run: simulate -o out.csv
// exit: 1
// stderr: structure_numerically_singular_loop.mo:6:7: error: the initialisation of model 'M' failed at t = 0: Newton's method did not converge (the Jacobian is singular: 'y' is not determined at this point)
// files: !out.csv !out.csv.part
model M
  Real x(start = 0);
  Real y(start = 0);
equation
  x + y = time;
  2*x + 2*y = 2*time + 1;
end M;
