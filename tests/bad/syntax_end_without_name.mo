// Bad input: 'end;' without the class name.
// run: check
// exit: 1
// stderr: syntax_end_without_name.mo:9:4: error: 'end' must repeat the class name: expected 'end M;', found ';'
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end;
