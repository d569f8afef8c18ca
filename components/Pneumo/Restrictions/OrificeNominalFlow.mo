within Pneumo.Restrictions;
model OrificeNominalFlow "ISO 6358-1 restriction parametrised by the nominal flow Qn of a datasheet (ISO 6358-3 style conversion, b and subsonicIndex assumed)"
  extends Pneumo.Restrictions.OrificeISO6358(C = Qn/(p1_nominal*sqrt(Medium.T0/T_nominal)*(1 - ((p2_nominal/p1_nominal - b)/(1 - b))^2)^subsonicIndex));
  parameter Pneumo.Types.VolumeFlowRate Qn = 100/60000
    "Nominal flow (ANR, at the ISO 6358-1 reference state) at p1_nominal to p2_nominal (100 l/min: FESTO MPYE-5-M5-010-B datasheet value, verify)";
  parameter Pneumo.Types.AbsolutePressure p1_nominal = 7e5
    "Upstream absolute pressure of the nominal-flow test (6 bar gauge)";
  parameter Pneumo.Types.AbsolutePressure p2_nominal = 6e5
    "Downstream absolute pressure of the nominal-flow test (1 bar pressure drop)";
  parameter Pneumo.Types.Temperature T_nominal = Medium.T0
    "Upstream temperature of the nominal-flow test (20 degC)";
end OrificeNominalFlow;
