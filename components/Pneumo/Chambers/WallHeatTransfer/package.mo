within Pneumo.Chambers;
package WallHeatTransfer "Heat transfer between the gas of a chamber and its wall, replaceable in every chamber (redeclare model HeatTransfer = ...)"
  annotation(Documentation(info = "Each law extends PartialHeatTransfer: from the gas temperature T it gives the heat flow Q_flow from the wall into the gas. A chamber uses it when its thermo = HeatTransfer."));
end WallHeatTransfer;
