// Bad input: sqrt of a negative number after t = 2, the rows until then are kept.
// run: simulate --stop 4 --interval 0.5 -o out.csv
// exit: 1
// stderr: pneumo: the run stopped at t = 2; the rows computed until then are in 'out.csv.part' (incomplete)
// stderr-has: pneumo: error: IDA failed at t = 2: IDA_TOO_MUCH_WORK (At t = 2, 100000 steps taken before reaching tout.); likely cause: a residual evaluated to NaN or Inf (division by zero, sqrt or log of a negative number?): equation 'der(x) = sqrt(2 - time)' at numerics_nan_in_residual.mo:10:3 (involving x) at t = 2
// files: out.csv.part !out.csv
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = sqrt(2 - time);
end M;
