// Bad input: a start value that is not a number.
// run: simulate -o out.csv
// exit: 1
// stderr: init_start_value_nan.mo:6:7: error: the initialisation of model 'M' failed at t = 0: Newton's method did not converge on the equation solving x, with the values of the blocks before it (a residual is not finite (NaN or infinity) at the start values)
// files: !out.csv !out.csv.part
model M
  Real x(start = sqrt(-1), fixed = true);
equation
  der(x) = -x;
end M;
