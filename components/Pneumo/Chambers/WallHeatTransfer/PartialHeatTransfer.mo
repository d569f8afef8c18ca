within Pneumo.Chambers.WallHeatTransfer;
partial model PartialHeatTransfer "Interface of a wall heat-transfer law: gas temperature in, heat flow from the wall into the gas out"
  parameter Real A(unit = "m2", min = 0) "Wall area (given by the chamber)";
  parameter Pneumo.Types.Temperature T_wall "Wall temperature, constant (given by the chamber)";
  input Pneumo.Types.Temperature T "Gas temperature";
  output Pneumo.Types.HeatFlowRate Q_flow "Heat flow from the wall into the gas";
end PartialHeatTransfer;
