/* ---------------------------------------------------------------------------
 * DoubleIntegrator: minimum-energy transfer of a unit mass (pneumo optimize
 * example, tests/optim).
 *
 * Problem:
 *   der(x) = v, der(v) = u;  x(0) = 0, v(0) = 0;  x(1) = 1, v(1) = 0;
 *   minimise J = integral of u^2 from 0 to 1.
 *
 * Closed form (Pontryagin: u is linear in time):
 *   u(t) = 6 - 12 t,  v(t) = 6 t - 6 t^2,  x(t) = 3 t^2 - 2 t^3,  J = 12.
 *
 * Run:
 *   pneumo optimize examples/optim/DoubleIntegrator.mo -o di.csv
 * ------------------------------------------------------------------------- */
model DoubleIntegratorPlant "A unit mass driven by a force u"
  input Real u(start = 0) "Force per unit mass";
  Real x(start = 0, fixed = true) "Position";
  Real v(start = 0, fixed = true) "Velocity";
equation
  der(x) = v;
  der(v) = u;
end DoubleIntegratorPlant;

optimization DoubleIntegrator(objectiveIntegrand = u^2, startTime = 0, finalTime = 1)
  extends DoubleIntegratorPlant;
constraint
  x(finalTime) = 1;
  v(finalTime) = 0;
end DoubleIntegrator;
