// Bad input: a hose with no segments.
// run: simulate -o out.csv
// exit: 1
// stderr: $LIB/Pneumo/Lines/Hose.mo:45:16: error: index 0 is out of range for 'hose.p', whose dimension has size 0 (in 'hose')
// files: !out.csv !out.csv.part
model M
  Pneumo.Sources.FixedPressure source(p = 2e5);
  Pneumo.Lines.Hose hose(N = 0);
equation
  connect(source.port, hose.port_a);
end M;
