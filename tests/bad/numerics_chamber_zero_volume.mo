// Bad input: a chamber with zero volume.
// run: simulate -o out.csv
// exit: 1
// stderr: $LIB/Pneumo/Chambers/Volume.mo:22:3: error: assertion failed for the parameters of tank: Volume: the volume V must be positive (m3; 1e-4 is 0.1 litre)
// stderr-has: numerics_chamber_zero_volume.mo:8:35: note: 'tank.V' = 0
// files: !out.csv !out.csv.part
model M
  Pneumo.Chambers.Volume tank(V = 0, p_start = 6e5);
  Pneumo.Restrictions.OrificeISO6358 orifice;
  Pneumo.Sources.Atmosphere atmosphere;
equation
  connect(tank.ports[1], orifice.port_a);
  connect(orifice.port_b, atmosphere.port);
end M;
