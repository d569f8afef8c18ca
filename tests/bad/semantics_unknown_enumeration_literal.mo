// Bad input: an enumeration value that does not exist.
// run: check
// exit: 1
// stderr: semantics_unknown_enumeration_literal.mo:6:65: error: enumeration 'Pneumo.Types.Thermo' has no literal 'Magic'; its literals are: Isothermal, Adiabatic, Polytropic, HeatTransfer
model M
  Pneumo.Chambers.Volume tank(V = 1e-4, p_start = 6e5, thermo = Pneumo.Types.Thermo.Magic);
  Pneumo.Restrictions.OrificeISO6358 orifice;
  Pneumo.Sources.Atmosphere atmosphere;
equation
  connect(tank.ports[1], orifice.port_a);
  connect(orifice.port_b, atmosphere.port);
end M;
