package Pneumo "Component library of pneumo: pneumatic drives"
  annotation(version = "0.1.0",
    Documentation(info = "Pneumo is the component library of the pneumo engine, written in the strict Modelica subset that pneumo accepts; it also reads in OpenModelica. All pressures are absolute, in Pa. Gas properties come from a replaceable package Medium (Pneumo.Media.Air by default). Gas ports carry energy as the stream variable h_outflow (Modelica stream semantics). See docs/components.md."));
end Pneumo;
