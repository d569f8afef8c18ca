within Pneumo.Chambers;
partial model PartialLumpedVolume "Gas of uniform state without ports: mass balance and a selectable energy balance in the net flows m_flow and H_flow; the extending model adds its ports, sets those flows, the gas volume V_gas and its rate dVdt"
  replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium "Gas in the component (redeclare with a Pneumo.Media package)";
  parameter Pneumo.Types.Thermo thermo = Pneumo.Types.Thermo.Isothermal
    "Thermodynamic model: Isothermal, Adiabatic, Polytropic or HeatTransfer";
  parameter Pneumo.Types.Temperature T_start = Medium.T0
    "Initial gas temperature, constant when isothermal (default: ISO 6358-1 reference temperature)";
  parameter Pneumo.Types.AbsolutePressure p_start = 1e5 "Initial absolute pressure";
  parameter Real n(unit = "1", min = 1) = 1.2
    "Polytropic index (thermo = Polytropic): between 1 (isothermal) and kappa = 1.4 (isentropic); 1.2 is the compromise of Richer and Hurmuzlu 2000";
  parameter Real A_wall(unit = "m2", min = 0) = 0.01257
    "Wall area for heat transfer (thermo = HeatTransfer; default: inner surface of a 20 mm x 200 mm muscle, pi*0.02*0.2)";
  parameter Pneumo.Types.Temperature T_wall = T_start "Wall temperature (thermo = HeatTransfer), constant";
  replaceable model HeatTransfer = Pneumo.Chambers.WallHeatTransfer.ConstantCoefficient
    constrainedby Pneumo.Chambers.WallHeatTransfer.PartialHeatTransfer "Wall heat-transfer law (thermo = HeatTransfer)";
  HeatTransfer heatTransfer(A = A_wall, T_wall = T_wall) "Heat exchange with the wall (used when thermo = HeatTransfer)";
  Pneumo.Types.AbsolutePressure p(start = p_start, fixed = true) "Gas pressure (state)";
  Pneumo.Types.Temperature T(start = T_start) "Gas temperature (a state for Adiabatic and HeatTransfer)";
  Pneumo.Types.Mass m "Gas mass";
  Real U(unit = "J") "Internal energy of the gas, m*cv*T";
  Pneumo.Types.Volume V_gas "Gas volume";
  Real dVdt(unit = "m3/s") "Rate of change of the gas volume";
  Pneumo.Types.MassFlowRate m_flow "Net mass flow rate into the gas, over all ports";
  Pneumo.Types.HeatFlowRate H_flow "Net enthalpy flow into the gas, over all ports";
  Pneumo.Types.HeatFlowRate Q_flow "Heat flow from the wall into the gas (for Isothermal and Polytropic: the heat the assumption implies)";
initial equation
  // The temperature is a state only when the energy balance is solved
  if thermo == Pneumo.Types.Thermo.Adiabatic or thermo == Pneumo.Types.Thermo.HeatTransfer then
    T = T_start;
  end if;
equation
  heatTransfer.T = T;
  // Ideal gas law and internal energy
  m = p*V_gas/(Medium.R*T);
  U = m*Medium.cv*T;
  if thermo == Pneumo.Types.Thermo.Isothermal then
    // Constant temperature; mass balance dm/dt = m_flow written for p
    T = T_start;
    V_gas*der(p) = Medium.R*T*m_flow - p*dVdt;
    Q_flow = Medium.cv*T*m_flow - H_flow + p*dVdt;
  elseif thermo == Pneumo.Types.Thermo.Polytropic then
    // p/rho^n constant: temperature from pressure; mass balance written for p
    T = T_start*(p/p_start)^((n - 1)/n);
    V_gas*der(p) = n*(Medium.R*T*m_flow - p*dVdt);
    Q_flow = Medium.cv*(T*m_flow + m*T*(n - 1)/n*der(p)/p) - H_flow + p*dVdt;
  else
    // Energy balance dU/dt = H_flow + Q_flow - p dV/dt with mass balance dm/dt = m_flow, written for p and T
    Q_flow = if thermo == Pneumo.Types.Thermo.HeatTransfer then heatTransfer.Q_flow else 0;
    V_gas*der(p) = (Medium.kappa - 1)*(H_flow + Q_flow) - Medium.kappa*p*dVdt;
    m*Medium.cv*der(T) = H_flow + Q_flow - p*dVdt - Medium.cv*T*m_flow;
  end if;
end PartialLumpedVolume;
