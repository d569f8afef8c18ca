within Pneumo.Restrictions;
model Tube "Pneumatic tube or line: its gas volume between two ISO 6358-1 restrictions that together have the tube's conductance"
  replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium "Gas in the component (redeclare with a Pneumo.Media package)";
  Pneumo.Interfaces.GasPort port_a "Gas port a";
  Pneumo.Interfaces.GasPort port_b "Gas port b";
  parameter Real L(unit = "m", min = 0) = 1 "Tube length";
  parameter Real d(unit = "m", min = 0) = 4e-3 "Inner diameter (4 mm: a 6 mm x 1 mm polyurethane tube)";
  parameter Real lambda(unit = "1", min = 0) = 0.03
    "Darcy friction factor used for the default conductance (turbulent flow in a smooth tube, Blasius 0.316 Re^-0.25 at Re about 1.2e4)";
  parameter Pneumo.Types.SonicConductance C = 1.992e-3*(3.14159265358979*d^2/4)/sqrt(1 + lambda*L/d)
    "Sonic conductance of the whole tube (default: ideal nozzle of the bore area, S = 5.02 C, reduced by friction; an estimate, measure or take from the maker's chart)";
  parameter Pneumo.Types.PressureRatio b = 0.3 "Critical pressure ratio of the tube (estimate)";
  parameter Real subsonicIndex(unit = "1", min = 0) = 0.5 "Subsonic index (ISO 6358-1 default)";
  parameter Pneumo.Types.Thermo thermo = Pneumo.Types.Thermo.Isothermal
    "Thermodynamics of the gas in the tube (isothermal: a thin tube exchanges heat fast)";
  parameter Pneumo.Types.AbsolutePressure p_start = 1e5 "Initial pressure in the tube";
  parameter Pneumo.Types.Temperature T_start = Medium.T0 "Initial (isothermal: constant) gas temperature";
  Pneumo.Types.MassFlowRate m_flow_a "Mass flow rate into the tube at port_a";
  Pneumo.Types.MassFlowRate m_flow_b "Mass flow rate into the tube at port_b";
  Pneumo.Restrictions.OrificeISO6358 resistance_a(redeclare package Medium = Medium, C = 1.41421356237310*C, b = b, subsonicIndex = subsonicIndex) "First half of the tube's resistance";
  Pneumo.Chambers.Volume volume(redeclare package Medium = Medium, nPorts = 2, V = 3.14159265358979*d^2/4*L, thermo = thermo, p_start = p_start, T_start = T_start) "Gas volume of the tube";
  Pneumo.Restrictions.OrificeISO6358 resistance_b(redeclare package Medium = Medium, C = 1.41421356237310*C, b = b, subsonicIndex = subsonicIndex) "Second half of the tube's resistance";
equation
  // port_a - resistance - volume - resistance - port_b
  connect(port_a, resistance_a.port_a);
  connect(resistance_a.port_b, volume.ports[1]);
  connect(volume.ports[2], resistance_b.port_a);
  connect(resistance_b.port_b, port_b);
  m_flow_a = port_a.m_flow;
  m_flow_b = port_b.m_flow;
end Tube;
