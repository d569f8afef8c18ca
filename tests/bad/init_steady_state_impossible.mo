// Bad input: --init steady for a state that never stops moving.
// run: simulate --init steady -o out.csv
// exit: 1
// stderr: init_steady_state_impossible.mo:6:7: error: the initialisation of model 'M' is over- and under-determined: 2 equations compete for 1 unknown (der(x)), and nothing determines x (--init steady sets der(x) = 0 for every state); remove an initial equation, or set fixed = false on a start value that another equation already determines; add an initial equation, give a start value with fixed = true, or make a parameter fixed = true
// files: !out.csv !out.csv.part
model M
  Real x(start = 0);
equation
  der(x) = 1;
end M;
