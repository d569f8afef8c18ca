/* The exit paths of the generated binaries and the FMU (tests/codegen/test_exit_paths.cpp): a
   first-order lag of the input u (x = u (1 - exp(-t/tau)) for a constant u, the closed form the
   FMU's steps are checked against), and parameters that make it fail an assert(), call
   terminate() or turn its output into NaN at a chosen time. The output y is 5 + x while the
   model runs, so the simulated device's safe value 0 is told apart from it. */
model ExitPaths "A lag with a failing assertion, terminate() and a NaN output on demand"
  parameter Real tau(unit = "s") = 0.1 "Time constant";
  parameter Real tAssert(unit = "s") = 1e9 "assert() fails after this time";
  parameter Real tTerminate(unit = "s") = 1e9 "terminate() is called after this time";
  parameter Real tNan(unit = "s") = 1e9 "The output is NaN after this time";
  input Real u(start = 1) "Input";
  output Real y "Output: 5 + x, NaN after tNan";
  Real x(start = 0, fixed = true) "Lag state";
equation
  der(x) = (u - x) / tau;
  y = if time > tNan then sqrt(-1 - x * x) else 5 + x;
  assert(time <= tAssert, "ExitPaths: time past tAssert");
  when time > tTerminate then
    terminate("ExitPaths: tTerminate reached");
  end when;
  annotation(experiment(StartTime = 0, StopTime = 1, Interval = 0.001));
end ExitPaths;
