// Bad input: a hose with zero bore.
// run: simulate -o out.csv
// exit: 1
// stderr: $LIB/Pneumo/Lines/Hose.mo:79:3: error: assertion failed for the parameters of hose: Hose: the length L and the inner diameter d must be positive (m)
// stderr-has: numerics_hose_zero_diameter.mo:9:44: note: 'hose.d' = 0
// files: !out.csv !out.csv.part
model M
  Pneumo.Sources.FixedPressure source(p = 2e5);
  Pneumo.Lines.Hose hose(N = 4, L = 1, d = 0);
equation
  connect(source.port, hose.port_a);
end M;
