// Bad input: --set gives a parameter a value below its minimum.
// run: simulate --set orifice.b=-0.3 -o out.csv
// exit: 1
// stderr: $LIB/Pneumo/Restrictions/PartialOrificeISO6358.mo:6:40: error: --set orifice.b=-0.3: parameter 'orifice.b' = -0.3 is below its minimum 0: give it a value of at least 0
// files: !out.csv !out.csv.part
model M
  Pneumo.Chambers.Volume tank(V = 1e-4, p_start = 6e5);
  Pneumo.Restrictions.OrificeISO6358 orifice;
  Pneumo.Sources.Atmosphere atmosphere;
equation
  connect(tank.ports[1], orifice.port_a);
  connect(orifice.port_b, atmosphere.port);
end M;
