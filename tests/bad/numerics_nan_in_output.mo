// Bad input: log of a negative number in a variable no residual needs.
// run: simulate --stop 2 --interval 0.25 -o out.csv
// exit: 1
// stderr: pneumo: the run stopped at t = 0.75; the rows computed until then are in 'out.csv.part' (incomplete)
// stderr-has: numerics_nan_in_output.mo:9:8: error: 'y' is NaN at t = 1: the expression that computes it divides by zero, or takes sqrt or log of a negative number, there
// files: out.csv.part !out.csv
model M
  Real x(start = 1, fixed = true);
  Real y;
equation
  der(x) = -1;
  y = log(x - 0.1);
end M;
