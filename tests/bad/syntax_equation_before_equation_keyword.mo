// Bad input: an equation among the declarations.
// run: check
// exit: 1
// stderr: syntax_equation_before_equation_keyword.mo:7:3: error: an equation cannot stand among the declarations: write 'equation' on a line before it
model M
  Real x(start = 1, fixed = true);
  der(x) = -x;
end M;
