// Bad input: a variable named time, the name of the built-in time.
// run: simulate -o out.csv
// exit: 1
// stderr: semantics_variable_named_time.mo:7:8: error: a variable cannot be named 'time': that name is the built-in simulation time, which every equation that writes 'time' refers to; rename the variable
// files: !out.csv !out.csv.part
model M
  Real time;
equation
  time = 1;
end M;
