// Bad input: a when-equation closed by 'end if'.
// run: check
// exit: 1
// stderr: syntax_when_without_end_when.mo:12:7: error: expected 'when' after 'end' of the when-equation, found keyword 'if'
model M
  Real x(start = 1, fixed = true);
  discrete Real y(start = 0);
equation
  der(x) = -x;
  when x < 0.5 then
    y = 1;
  end if;
end M;
