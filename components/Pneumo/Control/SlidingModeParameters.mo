within Pneumo.Control;
partial block SlidingModeParameters "Parameters of the sliding-mode control, shared by SlidingMode and SampledSlidingMode"
  parameter Real lambda(unit = "1/s") = 10 "Slope of the sliding surface s = de + lambda e";
  parameter Real k(unit = "N.m") = 20 "Switching gain";
  parameter Real kv(unit = "N.m.s/rad") = 0 "Linear gain on s (0: pure switching law)";
  parameter Real phi(unit = "rad/s", min = 1e-12) = 0.05 "Boundary-layer width on s";
end SlidingModeParameters;
