// Bad input: a closing parenthesis without an opening one.
// run: check
// exit: 1
// stderr: syntax_stray_closing_parenthesis.mo:8:14: error: expected ';' at the end of the equation, found ')'
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x);
end M;
