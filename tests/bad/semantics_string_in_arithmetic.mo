// Bad input: a String parameter used as a number.
// run: check
// exit: 1
// stderr: semantics_string_in_arithmetic.mo:9:13: error: String 's' cannot be used in an expression
model M
  parameter String s = "fast";
  Real x(start = 1, fixed = true);
equation
  der(x) = -s*x;
end M;
