// Bad input: a solution that blows up at t = 1 (x' = x^2).
// run: simulate --stop 2 --interval 0.25 -o out.csv
// exit: 1
// stderr: pneumo: the run stopped at t = 0.75; the rows computed until then are in 'out.csv.part' (incomplete)
// stderr-has: pneumo: error: IDA failed at t = 0.9999781049: IDA_REP_RES_ERR (At t = 0.999978, repeated recoverable residual errors.); likely cause: a residual evaluated to NaN or Inf (division by zero, sqrt or log of a negative number?): equation 'der(x) = x^2' at numerics_diverges.mo:10:3 (involving x) at t = 0.9999781049
// files: out.csv.part !out.csv
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = x^2;
end M;
