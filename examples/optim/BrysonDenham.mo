/* ---------------------------------------------------------------------------
 * BrysonDenham: the double integrator with a state constraint, a classic
 * benchmark of optimal control (pneumo optimize example, tests/optim).
 *
 * Problem (A. E. Bryson, W. F. Denham and S. E. Dreyfus, "Optimal programming
 * problems with inequality constraints I", AIAA Journal 1(11), 1963; also
 * A. E. Bryson and Y.-C. Ho, Applied Optimal Control, 1975, sec. 3.11):
 *   der(x) = v, der(v) = u;  x(0) = 0, v(0) = 1;  x(1) = 0, v(1) = -1;
 *   x <= l with l = 1/9;  minimise J = 1/2 integral of u^2 from 0 to 1.
 *
 * Closed form for l <= 1/6: the constraint is active on [3l, 1-3l] and
 *   J = 4 / (9 l) = 4 for l = 1/9.
 *
 * Run:
 *   pneumo optimize examples/optim/BrysonDenham.mo -o bd.csv
 * ------------------------------------------------------------------------- */
optimization BrysonDenham(objectiveIntegrand = 0.5*u^2, startTime = 0, finalTime = 1)
  parameter Real l = 1/9 "Bound on the position";
  input Real u(start = 0) "Force per unit mass";
  Real x(start = 0, fixed = true) "Position";
  Real v(start = 1, fixed = true) "Velocity";
equation
  der(x) = v;
  der(v) = u;
constraint
  x <= l;
  x(finalTime) = 0;
  v(finalTime) = -1;
end BrysonDenham;
