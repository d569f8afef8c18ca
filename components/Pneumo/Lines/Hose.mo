within Pneumo.Lines;
model Hose "Pneumatic line (hose) of length L and inner diameter d discretised into N finite volumes on a staggered grid: mass, energy and momentum per segment, wall friction from the Reynolds number, optional wall heat transfer"
  replaceable package Medium = Pneumo.Media.Air constrainedby Pneumo.Media.PartialMedium "Gas in the hose";
  Pneumo.Interfaces.GasPort port_a "End a: momentum cell 1 between this port and volume 1 (connect a volume, a source or a restriction)";
  Pneumo.Interfaces.GasPort port_b "End b: the pressure of volume N (connect a restriction or a valve, or leave it unconnected for a closed end; not a volume or a pressure source)";
  parameter Integer N(min = 1) = 10 "Number of segments (finite volumes)";
  parameter Pneumo.Types.Length L = 1 "Length";
  parameter Pneumo.Types.Length d = 4e-3 "Inner diameter (4 mm: a 6 mm x 1 mm polyurethane hose)";
  parameter Pneumo.Types.Length roughness = 1.5e-6 "Absolute roughness of the inner wall (drawn plastic tube; 0 is a smooth wall)";
  parameter Boolean useFriction = true "= false: no wall friction (a lossless line)";
  parameter Real mu(unit = "Pa.s", min = 0) = 1.813e-5 "Dynamic viscosity of the gas (air at 20 degC), for the Reynolds number";
  parameter Real h_wall(unit = "W/(m2.K)", min = 0) = 0 "Gas-wall heat transfer coefficient; 0: adiabatic wall (about 24 for laminar flow in a 4 mm hose: Nu = 3.66, k = 0.026 W/(m.K))";
  parameter Pneumo.Types.Temperature T_wall = T_start "Wall temperature (for h_wall > 0)";
  parameter Pneumo.Types.AbsolutePressure p_start = 1e5 "Initial pressure in every segment";
  parameter Pneumo.Types.Temperature T_start = Pneumo.Media.Air.T0 "Initial temperature in every segment";
  final parameter Real A(unit = "m2") = Pneumo.Constants.pi*d^2/4 "Flow cross-section";
  final parameter Pneumo.Types.Length dx = L/N "Segment length";
  final parameter Pneumo.Types.Volume V_seg = A*dx "Gas volume of one segment";
  final parameter Pneumo.Types.Length l_cell[N] = {if i == 1 then dx/2 else dx for i in 1:N} "Length of momentum cell i: between the centres of segments i-1 and i (half a segment from port_a for i = 1)";
  final parameter Real A_wall_seg(unit = "m2") = Pneumo.Constants.pi*d*dx "Inner wall area of one segment";
  final parameter Pneumo.Types.Velocity c_start = sqrt(Medium.kappa*Medium.R*T_start) "Speed of sound at T_start";
  final parameter Pneumo.Types.Time t_wave = L/c_start "Travel time of a pressure wave from end to end at T_start";
  Pneumo.Types.AbsolutePressure p[N](each start = p_start, each fixed = true) "Pressure of segment i (at its centre)";
  Pneumo.Types.Temperature T[N](each start = T_start, each fixed = true) "Temperature of segment i";
  Pneumo.Types.MassFlowRate m_flow[N + 1](each start = 0) "Mass flow rate across face i towards port_b: into segment i from segment i-1 (from port_a for i = 1; face N+1 is port_b)";
  Pneumo.Types.Density rho[N] "Density of segment i";
  Pneumo.Types.Density rho_cell[N] "Density in momentum cell i: mean of the two segments it joins (segment 1 for i = 1)";
  Pneumo.Types.Mass m[N] "Gas mass of segment i";
  Real U[N](each unit = "J") "Internal energy of segment i";
  Pneumo.Types.HeatFlowRate H_flow[N + 1] "Enthalpy flow across face i towards port_b (upwind)";
  Pneumo.Types.HeatFlowRate Q_flow[N] "Heat flow from the wall into segment i";
  Pneumo.Types.Pressure dp_friction[N] "Friction pressure drop in momentum cell i, in the direction of m_flow[i]";
  Real Re[N](each unit = "1") "Reynolds number of momentum cell i";
  Pneumo.Types.Mass m_total "Gas mass in the hose";
  Real U_total(unit = "J") "Internal energy of the gas in the hose";
initial equation
  // Released at rest
  for i in 1:N loop
    m_flow[i] = 0;
  end for;
equation
  // Ends: port_a feeds momentum cell 1, port_b sees segment N
  port_a.m_flow = m_flow[1];
  port_b.m_flow = -m_flow[N + 1];
  port_b.p = p[N];
  port_a.h_outflow = Medium.cp*T[1];
  port_b.h_outflow = Medium.cp*T[N];
  // Upwind enthalpy across the faces: from the side the gas comes from
  H_flow[1] = noEvent(if m_flow[1] > 0 then m_flow[1]*inStream(port_a.h_outflow) else m_flow[1]*Medium.cp*T[1]);
  for i in 2:N loop
    H_flow[i] = noEvent(if m_flow[i] > 0 then m_flow[i]*Medium.cp*T[i - 1] else m_flow[i]*Medium.cp*T[i]);
  end for;
  H_flow[N + 1] = noEvent(if m_flow[N + 1] > 0 then m_flow[N + 1]*Medium.cp*T[N] else m_flow[N + 1]*inStream(port_b.h_outflow));
  // Segments: ideal gas; mass balance dm/dt = in - out and energy balance dU/dt = H_in - H_out + Q, written for p and T
  for i in 1:N loop
    rho[i] = p[i]/(Medium.R*T[i]);
    m[i] = rho[i]*V_seg;
    U[i] = m[i]*Medium.cv*T[i];
    Q_flow[i] = h_wall*A_wall_seg*(T_wall - T[i]);
    V_seg*der(p[i]) = (Medium.kappa - 1)*(H_flow[i] - H_flow[i + 1] + Q_flow[i]);
    m[i]*Medium.cv*der(T[i]) = H_flow[i] - H_flow[i + 1] + Q_flow[i] - Medium.cv*T[i]*(m_flow[i] - m_flow[i + 1]);
  end for;
  // Momentum cells between segment centres (cell 1: half a segment from port_a); convective momentum flux neglected (Mach << 1)
  rho_cell[1] = rho[1];
  for i in 2:N loop
    rho_cell[i] = (rho[i - 1] + rho[i])/2;
  end for;
  for i in 1:N loop
    Re[i] = abs(m_flow[i])*d/(A*mu);
    // Darcy-Weisbach dp = lambda (l/d) rho v|v|/2 written as (l/d) mu/(2 rho A d) m_flow (lambda Re), regular at zero flow
    dp_friction[i] = if useFriction then l_cell[i]/d*mu/(2*rho_cell[i]*A*d)*m_flow[i]*Pneumo.Lines.frictionFactorTimesRe(Re[i], roughness/d) else 0;
  end for;
  l_cell[1]*der(m_flow[1]) = A*(port_a.p - p[1] - dp_friction[1]);
  for i in 2:N loop
    l_cell[i]*der(m_flow[i]) = A*(p[i - 1] - p[i] - dp_friction[i]);
  end for;
  m_total = sum(m);
  U_total = sum(U);
  assert(L > 0 and d > 0, "Hose: the length L and the inner diameter d must be positive (m)");
end Hose;
