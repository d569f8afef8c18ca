within Pneumo;
package Chambers "Gas volumes: rigid chambers and the partial chamber that muscles and cylinders extend"
  annotation(Documentation(info = "Chambers store mass and energy. PartialLumpedVolume holds the balances, PartialChamber adds one port; Volume and VolumeTwoPort are rigid."));
end Chambers;
