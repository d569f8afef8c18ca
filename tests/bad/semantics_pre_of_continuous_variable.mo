// Bad input: pre() of a continuous variable outside a when-clause.
// run: simulate -o out.csv
// exit: 1
// stderr: semantics_pre_of_continuous_variable.mo:11:3: error: pre(x) outside a when-clause: 'x' is a continuous variable, whose left limit is itself; pre() applies to discrete-time variables (assigned in a when-clause, discrete, Integer or Boolean), and to continuous ones only inside when-clauses
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
  Real z;
equation
  der(x) = -x;
  z = pre(x);
end M;
