within Pneumo.Interfaces;
partial model PartialTwoPort "Component with two gas ports that stores neither mass nor energy (isenthalpic, adiabatic)"
  replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium "Gas in the component (redeclare with a Pneumo.Media package)";
  Pneumo.Interfaces.GasPort port_a "Gas port a (positive m_flow enters here)";
  Pneumo.Interfaces.GasPort port_b "Gas port b (positive m_flow leaves here)";
  Pneumo.Types.MassFlowRate m_flow "Mass flow rate from port_a to port_b";
  Pneumo.Types.Pressure dp "Pressure difference port_a.p - port_b.p";
equation
  // No storage: what enters at port_a leaves at port_b
  port_a.m_flow = m_flow;
  port_b.m_flow = -m_flow;
  // Pressure difference across the component
  dp = port_a.p - port_b.p;
  // Isenthalpic: the gas leaves with the enthalpy it came in with (no heat, no work, no storage)
  port_a.h_outflow = inStream(port_b.h_outflow);
  port_b.h_outflow = inStream(port_a.h_outflow);
end PartialTwoPort;
