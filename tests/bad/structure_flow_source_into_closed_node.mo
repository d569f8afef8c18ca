// Bad input: a mass flow source feeding a fixed pressure through nothing but a junction.
// run: check
// exit: 1
// stderr: structure_flow_source_into_closed_node.mo:5:7: error: model 'M' is structurally singular: 13 equations for 13 unknowns, but they cannot all be solved; 4 equation(s) compete for 3 variable(s) (remove one of them, or a connect() that duplicates an equation); no equation determines 4 variables (add an equation, a binding, or connect the component)
model M
  Pneumo.Sources.MassFlowSource source(m_flow = 1e-3);
  Pneumo.Sources.FixedPressure sink(p = 1e5);
  Pneumo.Sources.FixedPressure other(p = 2e5);
equation
  connect(source.port, sink.port);
  connect(sink.port, other.port);
end M;
