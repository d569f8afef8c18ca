within Pneumo.Sources;
model MassFlowSource "Ideal source of a prescribed mass flow at a prescribed temperature (a compressor, a leak, a test bench)"
  extends Pneumo.Interfaces.PartialOnePort;
  input Pneumo.Types.MassFlowRate m_flow_in "Mass flow rate delivered into the circuit (negative: drawn from it)";
  parameter Pneumo.Types.Temperature T = Medium.T0
    "Temperature of the delivered gas (default: ISO 6358-1 reference temperature, 293.15 K)";
equation
  // The source delivers m_flow_in, whatever the pressure
  m_flow = -m_flow_in;
  // Delivered gas has the source temperature
  port.h_outflow = Medium.cp*T;
end MassFlowSource;
