within Pneumo.Control;
partial block PSMCParameters "Gains of the proxy-based sliding mode control, shared by PSMC and SampledPSMC"
  parameter Real K(unit = "N.m/rad") = 20 "Proportional gain of the proxy coupling (P)";
  parameter Real B(unit = "N.m.s/rad") = 1 "Derivative gain of the proxy coupling (D)";
  parameter Real L(unit = "N.m/(rad.s)") = 10 "Integral gain of the proxy coupling (I)";
  parameter Pneumo.Types.Time H(min = 0) = 0.05 "Sliding-surface time constant (seed: H = 1/H_s)";
end PSMCParameters;
