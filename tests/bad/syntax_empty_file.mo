// Bad input: a file without any class.
// run: check
// exit: 1
// stderr: syntax_empty_file.mo:1:1: error: no model in this file: define 'model Name ... end Name;' or choose one with --model
