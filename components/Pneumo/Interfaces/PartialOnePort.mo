within Pneumo.Interfaces;
partial model PartialOnePort "Component with one gas port"
  replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium "Gas in the component (redeclare with a Pneumo.Media package)";
  Pneumo.Interfaces.GasPort port "Gas port";
  Pneumo.Types.MassFlowRate m_flow "Mass flow rate into the component through port";
equation
  // Flow through the port, positive into the component
  port.m_flow = m_flow;
end PartialOnePort;
