// Bad input: a name with a non-ASCII letter.
// run: check
// exit: 1
// stderr: syntax_non_ascii_name.mo:6:8: error: unexpected non-ASCII character (byte 195) in model text: names use ASCII letters, digits and '_' only; other text belongs in strings and comments
model M
  Real ä(start = 1, fixed = true);
equation
  der(ä) = -ä;
end M;
