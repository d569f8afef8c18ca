within Pneumo.Control;
partial block FuzzyPDParameters "Scalings of the fuzzy PD controller, shared by FuzzyPD and SampledFuzzyPD"
  parameter Real ke(unit = "1/rad") = 2 "Error normalisation (1/ke is the error for a full output)";
  parameter Real kde(unit = "s/rad") = 0.2 "Error-rate normalisation";
  parameter Pneumo.Types.Torque ku = 20 "Output scaling: torque for v = 1";
end FuzzyPDParameters;
