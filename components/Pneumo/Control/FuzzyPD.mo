within Pneumo.Control;
block FuzzyPD "Mamdani fuzzy PD controller (continuous)"
  extends Pneumo.Control.PartialController;
  extends Pneumo.Control.FuzzyPDParameters;
  Pneumo.Control.FuzzyInference fuzzy;
equation
  fuzzy.en = ke*e;
  fuzzy.den = kde*de;
  u = noEvent(min(max(ku*fuzzy.v, -u_max), u_max));
end FuzzyPD;
