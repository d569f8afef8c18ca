within Pneumo.Chambers;
model Volume "Rigid gas volume with uniform state and nPorts ports (as Modelica.Fluid's ClosedVolume): isothermal, adiabatic, polytropic or with wall heat transfer"
  extends Pneumo.Chambers.PartialLumpedVolume(A_wall = 6*V^(2/3));
  parameter Pneumo.Types.Volume V = 1e-4 "Geometric volume (0.1 litre)";
  parameter Integer nPorts = 1 "Number of ports: a line or a chain of volumes uses 2, so that it needs no three-way connection, whose stream mixing couples every flow of the line";
  Pneumo.Interfaces.GasPort ports[nPorts] "Gas ports, all at the volume's pressure";
equation
  for i in 1:nPorts loop
    // Uniform pressure: every port sees the volume's pressure
    ports[i].p = p;
    // Gas leaving through any port has the volume's enthalpy
    ports[i].h_outflow = Medium.cp*T;
  end for;
  // Net flows over the ports, positive into the volume; the enthalpy carried in at each port is
  // the arriving enthalpy when filling, the volume's own when emptying
  m_flow = sum(ports[i].m_flow for i in 1:nPorts);
  H_flow = sum(noEvent(if ports[i].m_flow > 0 then ports[i].m_flow*inStream(ports[i].h_outflow) else ports[i].m_flow*Medium.cp*T) for i in 1:nPorts);
  // Rigid
  V_gas = V;
  dVdt = 0;
  // A chamber holds gas only with a positive volume
  assert(V > 0, "Volume: the volume V must be positive (m3; 1e-4 is 0.1 litre)");
end Volume;
