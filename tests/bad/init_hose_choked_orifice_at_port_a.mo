// Bad input: a choked orifice feeding a hose's port_a (a momentum cell): the orifice's flow
// does not depend on the pressure at port_a, which is then undetermined (feed port_b instead).
// run: simulate -o out.csv
// exit: 1
// stderr: init_hose_choked_orifice_at_port_a.mo:7:7: error: the initialisation of model 'M' failed at t = 0: Newton's method did not converge on the equation solving orifice.port_b.p, with the values of the blocks before it (the Jacobian is singular: 'orifice.port_b.p' is not determined at this point)
// files: !out.csv !out.csv.part
model M
  Pneumo.Sources.FixedPressure source(p = 6e5);
  Pneumo.Restrictions.OrificeISO6358 orifice(C = 4e-9, b = 0.3);
  Pneumo.Lines.Hose hose(N = 5, L = 1, p_start = 1e5);
equation
  connect(source.port, orifice.port_a);
  connect(orifice.port_b, hose.port_a);
end M;
