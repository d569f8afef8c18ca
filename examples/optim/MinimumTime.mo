/* ---------------------------------------------------------------------------
 * MinimumTime: the fastest rest-to-rest move of a unit mass over a unit
 * distance with a bounded force (pneumo optimize example, tests/optim).
 *
 * Problem:
 *   der(x) = v, der(v) = u, |u| <= 1;  x(0) = 0, v(0) = 0;  x(T) = 1, v(T) = 0;
 *   minimise T (free final time).
 *
 * Closed form (bang-bang): u = +1 for t < T/2, -1 after; T = 2 sqrt(1) = 2 s.
 *
 * Run:
 *   pneumo optimize examples/optim/MinimumTime.mo -o mintime.csv
 * ------------------------------------------------------------------------- */
optimization MinimumTime(objective = finalTime, startTime = 0,
                         finalTime(free = true, min = 0.5, max = 10, initialGuess = 1))
  input Real u(start = 0, min = -1, max = 1) "Force per unit mass";
  Real x(start = 0, fixed = true) "Position";
  Real v(start = 0, fixed = true) "Velocity";
equation
  der(x) = v;
  der(v) = u;
constraint
  x(finalTime) = 1;
  v(finalTime) = 0;
end MinimumTime;
