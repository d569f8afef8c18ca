// Bad input: a parenthesis that is never closed.
// run: check
// exit: 1
// stderr: syntax_unbalanced_parenthesis.mo:8:20: error: expected ')' to close the parenthesis, found ';'
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = (1 + 2*x;
end M;
