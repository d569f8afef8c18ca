within Pneumo.Sources;
model CompressorTank "Supply: a receiver tank charged by an on/off compressor whose pressure switch holds a set pressure range, protected by a relief valve"
  replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium "Gas in the component (redeclare with a Pneumo.Media package)";
  Pneumo.Interfaces.GasPort port "Outlet of the receiver";
  parameter Pneumo.Types.Volume V = 0.024 "Receiver volume (24 l, a common small-compressor receiver)";
  parameter Pneumo.Types.AbsolutePressure p_on = 7e5
    "Pressure switch: the compressor starts when the receiver falls below this (6 bar gauge)";
  parameter Pneumo.Types.AbsolutePressure p_off = 9e5
    "Pressure switch: the compressor stops when the receiver rises above this (8 bar gauge)";
  parameter Pneumo.Types.MassFlowRate m_flow_compressor = Medium.rho0*100/60000
    "Delivery of the running compressor (100 l/min ANR free air delivery, about 2 g/s)";
  parameter Pneumo.Types.Temperature T_compressor = Medium.T0
    "Temperature of the delivered air (after-cooled to the reference temperature)";
  parameter Pneumo.Types.AbsolutePressure p_relief = 1e6
    "Relief valve cracking pressure (9 bar gauge, above the switch range)";
  parameter Pneumo.Types.Pressure dp_relief = 0.5e5
    "Pressure rise above p_relief at which the relief valve is fully open";
  parameter Pneumo.Types.SonicConductance C_relief = 2e-8
    "Sonic conductance of the fully open relief valve (2 dm3/(s.bar), enough to pass the compressor's delivery)";
  parameter Pneumo.Types.Thermo thermo = Pneumo.Types.Thermo.Isothermal "Thermodynamics of the receiver";
  parameter Pneumo.Types.AbsolutePressure p_start = p_off "Initial receiver pressure (full)";
  parameter Pneumo.Types.Temperature T_start = Medium.T0 "Initial receiver temperature";
  parameter Boolean running_start = false "Compressor running at the start";
  Boolean running(start = running_start, fixed = true) "Compressor running (pressure switch state)";
  Pneumo.Types.AbsolutePressure p "Receiver pressure";
  Pneumo.Chambers.Volume tank(redeclare package Medium = Medium, V = V, thermo = thermo, p_start = p_start, T_start = T_start) "Receiver";
  Pneumo.Sources.MassFlowSource compressor(redeclare package Medium = Medium, T = T_compressor) "Compressor delivery";
  Pneumo.Restrictions.VariableOrificeISO6358 relief(redeclare package Medium = Medium, C = C_relief) "Relief valve to the atmosphere";
  Pneumo.Sources.Atmosphere exhaust(redeclare package Medium = Medium) "Relief valve outlet";
equation
  connect(tank.ports[1], port);
  connect(compressor.port, tank.ports[1]);
  connect(relief.port_a, tank.ports[1]);
  connect(relief.port_b, exhaust.port);
  p = tank.p;
  // Pressure switch with hysteresis: start below p_on, stop above p_off
  when p < p_on then
    running = true;
  elsewhen p > p_off then
    running = false;
  end when;
  compressor.m_flow_in = if running then m_flow_compressor else 0;
  // Relief valve opens in proportion to the overpressure (continuous, no events)
  relief.u = noEvent(min(1, max(0, (p - p_relief)/dp_relief)));
end CompressorTank;
