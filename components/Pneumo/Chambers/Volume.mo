within Pneumo.Chambers;
model Volume "Rigid gas volume with uniform state (isothermal, adiabatic, polytropic or with wall heat transfer)"
  extends Pneumo.Chambers.PartialChamber(A_wall = 6*V^(2/3));
  parameter Pneumo.Types.Volume V = 1e-4 "Geometric volume (0.1 litre)";
equation
  // Rigid
  V_gas = V;
  dVdt = 0;
  // A chamber holds gas only with a positive volume
  assert(V > 0, "Volume: the volume V must be positive (m3; 1e-4 is 0.1 litre)");
end Volume;
