within Pneumo.Chambers;
partial model PartialChamber "Gas chamber of uniform state with one port: mass balance and a selectable energy balance; the extending model sets the gas volume V_gas and its rate dVdt"
  extends Pneumo.Chambers.PartialLumpedVolume;
  Pneumo.Interfaces.GasPort port "Gas port";
equation
  // Flow through the port, positive into the chamber
  port.m_flow = m_flow;
  // Uniform pressure: the port sees the chamber pressure
  port.p = p;
  // Gas leaving the chamber has the chamber's enthalpy
  port.h_outflow = Medium.cp*T;
  // Enthalpy carried in by the flow: the arriving enthalpy when filling, the chamber's own when emptying
  H_flow = noEvent(if m_flow > 0 then m_flow*inStream(port.h_outflow) else m_flow*Medium.cp*T);
end PartialChamber;
