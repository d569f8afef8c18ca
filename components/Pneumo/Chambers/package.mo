within Pneumo;
package Chambers "Gas volumes: rigid chambers and the partial chamber that muscles and cylinders extend"
  annotation(Documentation(info = "Chambers store mass and energy. PartialLumpedVolume holds the balances and the replaceable wall heat transfer (WallHeatTransfer), PartialChamber adds one port (the muscle extends it); Volume is rigid, with nPorts ports."));
end Chambers;
