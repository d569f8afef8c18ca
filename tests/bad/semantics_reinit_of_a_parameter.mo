// Bad input: reinit() of a parameter.
// run: check
// exit: 1
// stderr: semantics_reinit_of_a_parameter.mo:11:5: error: reinit(k, ...) needs a state (a variable that appears differentiated, der(k))
model M
  parameter Real k = 1;
  Real x(start = 1, fixed = true);
equation
  der(x) = -k*x;
  when x < 0.5 then
    reinit(k, 2);
  end when;
end M;
