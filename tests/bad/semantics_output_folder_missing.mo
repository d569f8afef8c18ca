// Bad input: -o into a folder that does not exist.
// run: simulate -o nosuch/out.csv
// exit: 1
// stderr: pneumo: error: cannot write 'nosuch/out.csv.part.XXXXXX': No such file or directory; check that the folder exists and is writable, or choose another -o
// files: !out.csv !out.csv.part
model M
  Real x(start = 1, fixed = true);
equation
  der(x) = -x;
end M;
