// Bad input: 1/(t - 0.5): a singularity at t = 0.5.
// run: simulate --stop 1 --interval 0.25 -o out.csv
// exit: 1
// stderr: pneumo: the run stopped at t = 0.25; the rows computed until then are in 'out.csv.part' (incomplete)
// stderr-has: pneumo: error: IDA failed at t = 0.5: IDA_TOO_MUCH_WORK (At t = 0.5, 100000 steps taken before reaching tout.); likely cause: more than 100000 steps were needed before the next output time because the step size collapsed to h = 5.22862e-17: the model may have a singularity or a discontinuity not handled as an event near t = 0.5
// files: out.csv.part !out.csv
model M
  Real x(start = 0, fixed = true);
equation
  der(x) = 1/(time - 0.5);
end M;
