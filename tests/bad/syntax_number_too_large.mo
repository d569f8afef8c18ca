// Bad input: a literal beyond the range of double.
// run: check
// exit: 1
// stderr: syntax_number_too_large.mo:6:18: error: number '1e999' is out of the range of a double
model M
  Real x(start = 1e999, fixed = true);
equation
  der(x) = -x;
end M;
