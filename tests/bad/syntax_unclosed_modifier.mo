// Bad input: a modifier list that is never closed.
// run: check
// exit: 1
// stderr: syntax_unclosed_modifier.mo:6:33: error: expected ')' to close the modification, found ';'
model M
  Real x(start = 1, fixed = true;
equation
  der(x) = -x;
end M;
