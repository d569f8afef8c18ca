// Bad input: an if-equation without 'then'.
// run: check
// exit: 1
// stderr: syntax_if_equation_without_then.mo:9:5: error: expected 'then' after the condition, found keyword 'der'
model M
  Real x(start = 1, fixed = true);
equation
  if time > 1
    der(x) = -x;
  else
    der(x) = 0;
  end if;
end M;
