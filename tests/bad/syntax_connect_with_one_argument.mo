// Bad input: connect() with one connector.
// run: check
// exit: 1
// stderr: syntax_connect_with_one_argument.mo:11:25: error: expected ',' between the two connectors of connect(), found ')'
model M
  Pneumo.Chambers.Volume tank(V = 1e-4, p_start = 6e5);
  Pneumo.Restrictions.OrificeISO6358 orifice;
  Pneumo.Sources.Atmosphere atmosphere;
equation
  connect(tank.ports[1], orifice.port_a);
  connect(orifice.port_b);
end M;
