within Pneumo.Chambers.WallHeatTransfer;
model ConstantCoefficient "Convection with a constant coefficient: Q_flow = h A (T_wall - T) (the default)"
  extends Pneumo.Chambers.WallHeatTransfer.PartialHeatTransfer;
  parameter Real h(unit = "W/(m2.K)", min = 0) = 20
    "Convective heat transfer coefficient gas-wall (engineering estimate for a small pneumatic chamber, verify)";
equation
  Q_flow = h*A*(T_wall - T);
end ConstantCoefficient;
