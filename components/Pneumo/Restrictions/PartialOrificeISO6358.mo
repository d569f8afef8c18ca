within Pneumo.Restrictions;
partial model PartialOrificeISO6358 "ISO 6358-1:2013 flow law with laminar linearisation and flow in both directions; the sonic conductance is scaled by the variable opening"
  extends Pneumo.Interfaces.PartialTwoPort;
  parameter Pneumo.Types.SonicConductance C = 4e-9
    "Sonic conductance at full opening (0.4 dm3/(s.bar); with b = 0.3 gives about 100 l/min ANR at 7 bar to 6 bar absolute, the nominal flow of a FESTO MPYE-5-M5-010-B)";
  parameter Pneumo.Types.PressureRatio b = 0.3
    "Critical pressure ratio (typical of valves and fittings; an ideal nozzle would have 0.528)";
  parameter Real subsonicIndex(unit = "1", min = 0) = 0.5
    "Subsonic index (ISO 6358-1 default 0.5, the elliptic law)";
  parameter Pneumo.Types.PressureRatio pr_lam = 0.999
    "Pressure ratio above which the flow is linearised in the pressure difference (must lie between b and 1)";
  parameter Boolean useStreamTemperature = true
    "= true: the upstream temperature is that of the arriving gas (from its enthalpy); = false: the constant T below";
  parameter Pneumo.Types.Temperature T = Medium.T0
    "Upstream gas temperature used when useStreamTemperature = false (default: ISO 6358-1 reference temperature)";
  Real opening(unit = "1") "Factor on C: 1 for a fixed restriction, the metered opening of a valve path";
  Pneumo.Types.AbsolutePressure p_up(start = 1e5) "Upstream (higher) absolute pressure";
  Pneumo.Types.AbsolutePressure p_dn(start = 1e5) "Downstream (lower) absolute pressure";
  Pneumo.Types.PressureRatio pr(start = 1) "Pressure ratio p_dn/p_up";
  Real w(unit = "1") "Normalised subsonic coordinate (pr - b)/(1 - b)";
  Real phi_lam(unit = "1") "Flow function at pr = pr_lam, where the laminar branch starts";
  Real phi(unit = "1") "Flow function: 1 when choked, 0 at zero pressure drop";
  Real s_a(unit = "1", start = 0.5) "Weight of the gas arriving at port_a in T_up: 1 for flow a->b beyond the laminar band, 0 for b->a, a smooth step inside it";
  Pneumo.Types.Temperature T_up(start = Medium.T0) "Temperature of the gas arriving at the upstream port";
  Pneumo.Types.MassFlowRate m_flow_mag "Magnitude of the mass flow rate";
equation
  // Flow direction: the higher pressure is upstream
  p_up = noEvent(max(port_a.p, port_b.p));
  p_dn = noEvent(min(port_a.p, port_b.p));
  pr = p_dn/p_up;
  w = (pr - b)/(1 - b);
  // Value of the law at pr_lam (continuity of the laminar branch); parameters only, so no event
  phi_lam = if pr_lam <= b then 1 else (1 - ((pr_lam - b)/(1 - b))^2)^subsonicIndex;
  // ISO 6358-1 flow function: choked, subsonic, laminar linearisation (continuous, no events)
  phi = noEvent(if pr <= b then 1 elseif pr <= pr_lam then (1 - w^2)^subsonicIndex else phi_lam*(1 - pr)/(1 - pr_lam));
  // Upstream temperature from the enthalpy of the gas flowing in (h = cp*T); inside the laminar
  // band |dp| < (1 - pr_lam) p_up the two sides are blended by a C1 step, so that T_up stays
  // continuous when the flow reverses
  s_a = noEvent(if dp >= (1 - pr_lam)*p_up then 1 elseif dp <= -(1 - pr_lam)*p_up then 0
    else 0.5 + dp/((1 - pr_lam)*p_up)*(0.75 - 0.25*(dp/((1 - pr_lam)*p_up))^2));
  T_up = if useStreamTemperature then (s_a*inStream(port_a.h_outflow) + (1 - s_a)*inStream(port_b.h_outflow))/Medium.cp else T;
  // Mass flow magnitude from upstream density at the reference state
  m_flow_mag = opening*C*Medium.rho0*p_up*sqrt(Medium.T0/T_up)*phi;
  // Mass flow from port_a to port_b; reverse flow when port_b.p > port_a.p. The laminar branch
  // is written linear in dp (= m_flow_mag with its sign), so that its derivative does not hinge
  // on which of max/min wins a tie at dp = 0
  m_flow = noEvent(if pr > pr_lam then opening*C*Medium.rho0*sqrt(Medium.T0/T_up)*phi_lam/(1 - pr_lam)*dp
    elseif port_a.p >= port_b.p then m_flow_mag else -m_flow_mag);
end PartialOrificeISO6358;
