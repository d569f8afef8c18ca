// Bad input: an algebraic loop whose equations are linearly dependent.
// run: simulate -o out.csv
// exit: 1
// stderr: structure_numerically_singular_loop.mo:11:3: error: equation '2*x + 2*y = 1 + 2*time' no longer involves any unknown once the other equations of its algebraic loop are solved into it: it depends linearly on them, so 'x' is not determined; remove or change one of the dependent equations
// files: !out.csv !out.csv.part
model M
  Real x(start = 0);
  Real y(start = 0);
equation
  x + y = time;
  2*x + 2*y = 2*time + 1;
end M;
