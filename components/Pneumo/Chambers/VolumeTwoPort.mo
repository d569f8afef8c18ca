within Pneumo.Chambers;
model VolumeTwoPort "Rigid gas volume with two ports, inlet and outlet (as Modelica.Fluid's ClosedVolume with nPorts = 2): a line or a chain of volumes then needs no three-way connection, whose stream mixing couples every flow of the line"
  extends Pneumo.Chambers.PartialLumpedVolume(A_wall = 6*V^(2/3));
  parameter Pneumo.Types.Volume V = 1e-4 "Geometric volume (0.1 litre)";
  Pneumo.Interfaces.GasPort port_a "Gas port a";
  Pneumo.Interfaces.GasPort port_b "Gas port b";
  Pneumo.Types.MassFlowRate m_flow_a "Mass flow rate into the volume at port_a";
  Pneumo.Types.MassFlowRate m_flow_b "Mass flow rate into the volume at port_b";
equation
  // Flows through the ports, positive into the volume, and their sum
  port_a.m_flow = m_flow_a;
  port_b.m_flow = m_flow_b;
  m_flow = m_flow_a + m_flow_b;
  // Uniform pressure: both ports see the volume's pressure
  port_a.p = p;
  port_b.p = p;
  // Gas leaving through either port has the volume's enthalpy
  port_a.h_outflow = Pneumo.Media.Air.cp*T;
  port_b.h_outflow = Pneumo.Media.Air.cp*T;
  // Enthalpy carried in at each port: the arriving enthalpy when filling, the volume's own when emptying
  H_flow = noEvent(if m_flow_a > 0 then m_flow_a*inStream(port_a.h_outflow) else m_flow_a*Pneumo.Media.Air.cp*T)
    + noEvent(if m_flow_b > 0 then m_flow_b*inStream(port_b.h_outflow) else m_flow_b*Pneumo.Media.Air.cp*T);
  // Rigid
  V_gas = V;
  dVdt = 0;
  // A chamber holds gas only with a positive volume
  assert(V > 0, "VolumeTwoPort: the volume V must be positive (m3; 1e-4 is 0.1 litre)");
end VolumeTwoPort;
